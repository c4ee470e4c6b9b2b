/* wall_clock.c: the wall-clock publish schedule (contract in wall_clock.h). */
#include "wall_clock.h"

#include "bc_assert.h"

#include <math.h>

void sim_wall_clock_init(sim_wall_clock *c, double hz, uint64_t min_steps)
{
    BC_ASSERT(hz > 0.0 && isfinite(hz));
    c->period = 1.0 / hz;
    c->min_steps = min_steps ? min_steps : 1;
    c->next = 0.0;
    c->last_step = 0;
    c->started = 0;
}

int sim_wall_clock_due(sim_wall_clock *c, uint64_t step, double now)
{
    if (c->started && (step - c->last_step < c->min_steps || now < c->next))
        return 0;
    /* one period after the last frame was due; behind by more than a period (a stall, or
     * the first frame): one period from now */
    c->next = c->started ? c->next + c->period : now + c->period;
    if (c->next < now)
        c->next = now + c->period;
    c->last_step = step;
    c->started = 1;
    return 1;
}
