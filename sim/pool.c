/* pool.c: the worker team behind sph_pool_run (contract in pool.h).
 *
 * A generation counter under one mutex: run() stores the job, bumps the generation and
 * broadcasts; each worker runs its share, counts itself done and the last one signals the
 * caller. Workers sleep on a condition variable between jobs, so an idle simulator costs
 * nothing. The job is cheap to hand out (tens of microseconds), which matters at a few
 * hundred steps per second and three jobs per step. */
#include "pool.h"

#include "xalloc.h"

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>

struct sph_pool {
    int nthreads;
    pthread_t *threads;
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    unsigned long generation;
    int pending; /* workers that have not finished the current job */
    int quit;
    sph_pool_fn fn;
    void *ctx;
};

typedef struct worker_arg {
    sph_pool *p;
    int t;
} worker_arg;

static void *worker_main(void *arg)
{
    worker_arg wa = *(worker_arg *)arg;
    free(arg);
    sph_pool *p = wa.p;
    unsigned long seen = 0;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (p->generation == seen && !p->quit)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit)
            break;
        seen = p->generation;
        sph_pool_fn fn = p->fn;
        void *ctx = p->ctx;
        pthread_mutex_unlock(&p->mu);
        fn(ctx, wa.t, p->nthreads);
        pthread_mutex_lock(&p->mu);
        if (--p->pending == 0)
            pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

int sph_pool_create(sph_pool **out, int nthreads)
{
    *out = NULL;
    if (nthreads < 1)
        nthreads = 1;
    if (nthreads > 64)
        nthreads = 64;
    sph_pool *p = xcalloc(1, sizeof *p);
    p->nthreads = nthreads;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    p->threads = xcalloc((size_t)nthreads, sizeof *p->threads);
    for (int t = 1; t < nthreads; t++) {
        worker_arg *wa = xmalloc(sizeof *wa);
        wa->p = p;
        wa->t = t;
        int rc = pthread_create(&p->threads[t], NULL, worker_main, wa);
        if (rc) {
            free(wa);
            p->nthreads = t; /* destroy joins the ones that started */
            sph_pool_destroy(p);
            return -rc;
        }
    }
    *out = p;
    return 0;
}

void sph_pool_destroy(sph_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    for (int t = 1; t < p->nthreads; t++)
        pthread_join(p->threads[t], NULL);
    pthread_cond_destroy(&p->go);
    pthread_cond_destroy(&p->done);
    pthread_mutex_destroy(&p->mu);
    free(p->threads);
    free(p);
}

int sph_pool_threads(const sph_pool *p)
{
    return p->nthreads;
}

void sph_pool_run(sph_pool *p, sph_pool_fn fn, void *ctx)
{
    if (p->nthreads == 1) {
        fn(ctx, 0, 1);
        return;
    }
    pthread_mutex_lock(&p->mu);
    p->fn = fn;
    p->ctx = ctx;
    p->pending = p->nthreads - 1;
    p->generation++;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    fn(ctx, 0, p->nthreads);
    pthread_mutex_lock(&p->mu);
    while (p->pending > 0)
        pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
}
