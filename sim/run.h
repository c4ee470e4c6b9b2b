/* run.h: the simulator's run loop: steps a world, publishes frames on a schedule (every K-th
 * step or F frames per simulated second), optionally paced to the wall clock, with a progress
 * line (with % done and ETA when the end is known), CSV statistics rows and a closing line.
 * It prints only those (and two warnings: a clamped --dt-max, --realtime falling behind);
 * errors come back to the caller, who reports them. */
#ifndef BLOBCAST_SIM_RUN_H
#define BLOBCAST_SIM_RUN_H

#include "publish.h"
#include "sph.h"

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

typedef struct sim_run_config {
    uint64_t steps;              /* stop after this many steps; 0: no step limit */
    double until;                /* stop at this simulated time (s); 0: no time limit */
    double publish_hz;           /* frames per simulated second, used when publish_every is 0 */
    uint64_t publish_every;      /* publish every K-th step; 0: by publish_hz */
    double publish_wall_hz;      /* > 0: F frames per wall second, publish_every (if any) the
                                    least steps between them; publish_hz unused (wall_clock.h) */
    int realtime;                /* pace the simulated clock to the wall clock */
    int quiet;                   /* no progress line, no closing line */
    FILE *stats;                 /* a CSV header, then a row per published frame; NULL: none */
    volatile sig_atomic_t *stop; /* stop when *stop becomes non-zero; NULL: never */
} sim_run_config;

/* Where a run stopped on an error. */
typedef enum sim_run_failure {
    SIM_RUN_FAIL_NONE = 0,
    SIM_RUN_FAIL_PUBLISH, /* publishing a frame failed: code is the publisher's */
    SIM_RUN_FAIL_BLOWUP,  /* the state blew up: blowup holds the details */
    SIM_RUN_FAIL_STEP,    /* a step failed otherwise: code is sph_world_step's */
} sim_run_failure;

typedef struct sim_run_result {
    sim_run_failure failure;
    int code;          /* the failing call's code (0 when none) */
    uint64_t step;     /* the world's step when it failed */
    uint32_t bad_node; /* SIM_RUN_FAIL_PUBLISH with a frame error: the node at fault */
    sph_blowup blowup; /* SIM_RUN_FAIL_BLOWUP */
    double wall_s;     /* wall-clock seconds the run took */
    int interrupted;   /* stopped through *stop */
} sim_run_result;

/* No limits, no stats, no pacing, progress on, a frame every step. */
sim_run_config sim_run_config_default(void);

/* Runs w until a limit, *stop or an error; pub may be NULL (publish nothing). Returns 0, or
 * the negative code of the call that failed, with *res saying which (res is always filled). */
int sim_run(sph_world *w, sph_publisher *pub, const sim_run_config *cfg, sim_run_result *res);

/* The closing line ("N steps, t = ..., frames, guard ...") unless cfg->quiet. */
void sim_run_print_summary(const sph_world *w, const sph_publisher *pub, const sim_run_config *cfg,
                           const sim_run_result *res);

#endif
