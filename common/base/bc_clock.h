/* bc_clock.h: a clock's reading in seconds, the one conversion the simulator's step timing,
 * its run loop and the benchmarks share. CLOCK_MONOTONIC for wall time; CLOCK_THREAD_CPUTIME_ID
 * or CLOCK_PROCESS_CPUTIME_ID for CPU time (what a thread, or the process, spent whoever else
 * ran meanwhile). */
#ifndef BLOBCAST_BC_CLOCK_H
#define BLOBCAST_BC_CLOCK_H

#include <time.h>

static inline double bc_clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
