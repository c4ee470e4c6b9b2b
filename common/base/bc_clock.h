/* bc_clock.h: a clock's reading in seconds, milliseconds or nanoseconds, the one conversion
 * every timer in the tree shares (the simulator's step timing and run loop, the ray caster's
 * frame and pass timers, the viewer's CPU share, the ring's deadlines and identity, the
 * benchmarks and tests). CLOCK_MONOTONIC for wall time; CLOCK_THREAD_CPUTIME_ID or
 * CLOCK_PROCESS_CPUTIME_ID for CPU time (what a thread, or the process, spent whoever else
 * ran meanwhile); CLOCK_REALTIME for a date. */
#ifndef BLOBCAST_BC_CLOCK_H
#define BLOBCAST_BC_CLOCK_H

#include <stdint.h>
#include <time.h>

static inline double bc_clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double bc_clock_ms(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static inline uint64_t bc_clock_ns(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

#endif
