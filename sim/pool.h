/* pool.h: a fixed team of worker threads that run one function at a time over a range.
 *
 * sph_pool_run(p, fn, ctx) calls fn(ctx, t, nthreads) once for every t in [0, nthreads),
 * thread t = 0 on the caller, and returns when all are done. Each call is a full barrier:
 * everything the callee wrote is visible to the caller afterwards (mutex hand-off). The
 * simulator gives thread t the particles [n t / T, n (t+1) / T) so that every thread writes
 * only its own particles and results never depend on scheduling.
 *
 * Threads: one caller at a time. */
#ifndef BLOBCAST_SIM_POOL_H
#define BLOBCAST_SIM_POOL_H

typedef struct sph_pool sph_pool;
typedef void (*sph_pool_fn)(void *ctx, int t, int nthreads);

/* nthreads >= 1 (clamped to 64). Returns 0 or -errno (thread creation failed). */
int sph_pool_create(sph_pool **out, int nthreads);
void sph_pool_destroy(sph_pool *p); /* NULL is a no-op */
int sph_pool_threads(const sph_pool *p);
void sph_pool_run(sph_pool *p, sph_pool_fn fn, void *ctx);

/* The range [*lo, *hi) of n items that thread t of nthreads owns. */
static inline void sph_pool_range(unsigned n, int t, int nthreads, unsigned *lo, unsigned *hi)
{
    *lo = (unsigned)((unsigned long long)n * (unsigned)t / (unsigned)nthreads);
    *hi = (unsigned)((unsigned long long)n * (unsigned)(t + 1) / (unsigned)nthreads);
}

#endif
