/* test_sim_wall_clock.c: the wall-clock publish schedule (sim/wall_clock.h) on made-up clocks.
 *
 *  - the first state is always published;
 *  - steps shorter than the period: F frames a second on average (the phase is kept, so frames
 *    a step late do not lower the rate), never two closer than a period less one step;
 *  - steps longer than the period: the least step count between frames decides;
 *  - after a stall the frames resume one period apart, without a burst of the missed ones. */
#include "check.h"

#include <wall_clock.h>

/* Runs `steps` steps of `dt` wall seconds each (step k ends at k dt, the first state at 0),
 * records the published steps in out[] (up to cap) and returns their count. stall_at > 0
 * adds `stall` seconds to that step's end and every later one. */
static int run_clock(double hz, uint64_t min_steps, double dt, uint64_t steps, uint64_t stall_at,
                     double stall, uint64_t *out, double *when, int cap)
{
    sim_wall_clock c;
    sim_wall_clock_init(&c, hz, min_steps);
    int n = 0;
    for (uint64_t k = 0; k <= steps; k++) {
        double now = 1000.0 + k * dt + (stall_at && k >= stall_at ? stall : 0.0);
        if (sim_wall_clock_due(&c, k, now) && n < cap) {
            out[n] = k;
            when[n] = now;
            n++;
        }
    }
    return n;
}

int main(void)
{
    static uint64_t st[4096];
    static double at[4096];

    /* 12 Hz, steps of 23 ms (the main job at 43 steps/s), 10 s, at least 3 steps apart */
    int n = run_clock(12.0, 3, 0.023, 434, 0, 0.0, st, at, 4096);
    CHECK(n > 0 && st[0] == 0, "the first state: expected step 0 published, got %d frames", n);
    CHECK(n >= 119 && n <= 121, "12 Hz over 10 s of 23 ms steps: expected 120 +- 1 frames, got %d",
          n);
    int close = 0, few = 0;
    for (int i = 1; i < n; i++) {
        close += at[i] - at[i - 1] < 1.0 / 12.0 - 0.023 - 1e-9;
        few += st[i] - st[i - 1] < 3;
    }
    CHECK(close == 0, "expected no two frames closer than a period less a step, got %d", close);
    CHECK(few == 0, "expected frames at least 3 steps apart, got %d closer", few);

    /* 12 Hz, steps of 50 ms (slower than the period): every 3rd step, as --publish-every 3 */
    n = run_clock(12.0, 3, 0.050, 30, 0, 0.0, st, at, 4096);
    int every3 = n == 11;
    for (int i = 0; i < n && every3; i++)
        every3 = st[i] == 3 * (uint64_t)i;
    CHECK(every3,
          "50 ms steps, at least 3 apart: expected steps 0, 3, ..., 30 (11 frames), got %d "
          "frames, the second at step %llu",
          n, n > 1 ? (unsigned long long)st[1] : 0ull);

    /* min_steps 0 counts as 1: steps of 1 s at 12 Hz publish every step */
    n = run_clock(12.0, 0, 1.0, 9, 0, 0.0, st, at, 4096);
    CHECK(n == 10, "1 s steps at 12 Hz, no least count: expected every step (10 frames), got %d",
          n);

    /* a stall of 2 s at step 100 (10 ms steps, 10 Hz): in the 0.5 s after it, 5 or 6 frames
     * (one at its end, then one a period), not the 20 it missed */
    n = run_clock(10.0, 1, 0.010, 200, 100, 2.0, st, at, 4096);
    double end = 1000.0 + 100 * 0.010 + 2.0;
    int after = 0;
    for (int i = 0; i < n; i++)
        after += at[i] >= end - 1e-9 && at[i] < end + 0.5 - 1e-9;
    CHECK(after >= 5 && after <= 6,
          "after a 2 s stall: expected 5-6 frames in the next 0.5 s at 10 Hz, got %d", after);

    return test_finish("test_sim_wall_clock");
}
