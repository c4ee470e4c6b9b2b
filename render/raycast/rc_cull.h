/* rc_cull.h: interior culling (rc_cull.c): the nodes whose ball provably lies inside the
 * surface, left out of the drawn balls without changing a pixel. */
#ifndef BLOBCAST_RC_CULL_H
#define BLOBCAST_RC_CULL_H

#include "rc_lists.h"

/* Marks inside[i] = 1 for every node whose whole ball provably lies strictly inside the
 * surface (field > T everywhere in it), using its exact list. Returns how many. Runs on
 * two threads (pthreads) for large scenes; its cost is bounded (rc_cull.c). */
uint32_t rc_cull_interior(const core_node *nodes, const float *ball, const rc_lists *exact,
                          float threshold, core_field field, uint8_t *inside);
/* The culling's third-order bound of one term (exposed for its test): the largest
 * |d^3/dt^3 P(x + t v)| R^3 over unit v and points whose u = |x - p|^2 / R^2 lies in
 * [umin, umax], P = K^2 - T K (bounded) or K (classic) with K = s (1 - u)^2 taken as a
 * polynomial also past u = 1 (rc_cull.c). */
double rc_cull_third_bound(int classic, double umin, double umax, double s, double T);

/* The same proof on a thread of its own (rc_cull_job.c), on copies of its inputs taken here;
 * hash names the scene. poll: 1 done (inside[0..n) and *count filled), 0 still running, -1 the
 * job is of another scene (running or not: rc_cull_job_ended). abandon: the renderer lets go
 * (NULL: no-op); it never waits. */
typedef struct rc_cull_job rc_cull_job;
rc_cull_job *rc_cull_job_start(const core_node *nodes, const float *ball, const rc_lists *exact,
                               float threshold, core_field field, uint64_t hash);
int rc_cull_job_poll(rc_cull_job *j, uint64_t hash, uint8_t *inside, uint32_t *count);
int rc_cull_job_ended(const rc_cull_job *j); /* 1 once its proof has ended, whatever its scene */
void rc_cull_job_abandon(rc_cull_job *j);

#endif
