/* wall_clock.h: a publish schedule by the wall clock (blobcast-sim --publish-wall-hz).
 *
 * A live viewer draws the newest frame it finds, so the frames it can show a second are the
 * frames the simulator publishes a second. On a step schedule (every K-th step) that rate
 * follows the simulator's speed: the main job at 43 steps/s and K = 5 gave the viewer 8.6
 * frames a second however fast it drew (docs/viewer-live.md, "Tenth round"). This schedule
 * publishes F frames per wall second instead, with a least number of steps between two frames
 * so that a starved simulator does not spend its few steps on frames.
 *
 * The clock keeps its phase: the next frame is due one period after the last one was due,
 * not after it was published, so frames that come a step late do not lower the mean rate.
 * After a stall of more than a period it starts again from the stall's end (no burst of the
 * frames that were missed). Which steps are published never changes the simulation. */
#ifndef BLOBCAST_SIM_WALL_CLOCK_H
#define BLOBCAST_SIM_WALL_CLOCK_H

#include <stdint.h>

typedef struct sim_wall_clock {
    double period;      /* wall seconds between frames, 1 / F */
    uint64_t min_steps; /* at least this many steps between two frames (>= 1) */
    double next;        /* the wall time the next frame is due */
    uint64_t last_step; /* the step of the last frame */
    int started;        /* a frame was published */
} sim_wall_clock;

/* F frames per wall second (hz > 0, finite), at least min_steps steps apart (0 counts as 1). */
void sim_wall_clock_init(sim_wall_clock *c, double hz, uint64_t min_steps);

/* Whether the state at `step`, at wall time `now` (seconds, any monotonic origin), is to be
 * published; when it is, the clock moves on to the next frame. The first call is always due. */
int sim_wall_clock_due(sim_wall_clock *c, uint64_t step, double now);

#endif
