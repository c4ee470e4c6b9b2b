/* bench_stats.h: what every benchmark here needs to report a time: a clock in ms and the
 * median of a series (benchmarks report medians; see docs/benchmarks.md). */
#ifndef BLOBCAST_BENCH_STATS_H
#define BLOBCAST_BENCH_STATS_H

#include "bc_clock.h"

#include <math.h>
#include <stdlib.h>
#include <time.h>

/* The clock id's time in ms (CLOCK_MONOTONIC: wall; CLOCK_PROCESS_CPUTIME_ID: CPU). */
static inline double bench_clock_ms(clockid_t id)
{
    return bc_clock_ms(id);
}

static inline int bench_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Sorts v[0..n) and returns its median (NAN when n is 0). */
static inline double bench_median(double *v, int n)
{
    if (n <= 0)
        return NAN;
    qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

#endif
