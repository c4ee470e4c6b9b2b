/* rc_cull_job.c: the interior-culling proof (rc_cull.c) on a thread of its own.
 *
 * Why. The proof costs ~0.2 ms of CPU per node on fluid frames (seconds for 10k nodes, ~20 s
 * for 100k), and it pays back only over later frames of the same scene. In a window it ran
 * inside the first rc_render: the window stayed black for that long and ignored Esc. With
 * rc_set_cull_async on, rc_prepare.c starts a job instead and draws every box until the job
 * is done; the frame after that culls. Culling never changes a pixel (rc_cull.c), so the
 * pictures before and after are the same, only the time per frame drops.
 *
 * Ownership. A job works on its own copies (nodes, ball radii, the exact lists' ranges and
 * entries), never on the renderer's buffers, which the next scene overwrites. The renderer
 * holds at most one job, so at most one proof runs. It abandons a job whose scene is gone (a new
 * scene, the renderer's destruction) without waiting: the thread is detached, runs the proof to its
 * end and frees the job itself (the last of the two owners frees it: `owners` counts them down).
 */
#include "rc_cull.h"

#include "xalloc.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

struct rc_cull_job {
    atomic_int owners; /* 2 while both renderer and thread hold it */
    atomic_int done;   /* set by the thread once inside/count hold the result (release) */
    uint64_t hash;
    uint32_t n;
    core_node *nodes;
    float *ball;
    rc_lists lists; /* only range, index, nodes and max_count are set (rc_cull_interior's needs) */
    float threshold;
    core_field field;
    uint8_t *inside;
    uint32_t count;
};

static void job_release(rc_cull_job *j)
{
    if (atomic_fetch_sub_explicit(&j->owners, 1, memory_order_acq_rel) != 1)
        return;
    free(j->nodes);
    free(j->ball);
    free(j->lists.range);
    free(j->lists.index);
    free(j->inside);
    free(j);
}

static void job_prove(rc_cull_job *j)
{
    j->count = rc_cull_interior(j->nodes, j->ball, &j->lists, j->threshold, j->field, j->inside);
    /* pairs with the acquire load in rc_cull_job_poll: inside and count are complete */
    atomic_store_explicit(&j->done, 1, memory_order_release);
}

static void *job_main(void *arg)
{
    rc_cull_job *j = arg;
    job_prove(j);
    job_release(j);
    return NULL;
}

rc_cull_job *rc_cull_job_start(const core_node *nodes, const float *ball, const rc_lists *exact,
                               float threshold, core_field field, uint64_t hash)
{
    uint32_t n = exact->nodes;
    rc_cull_job *j = xcalloc(1, sizeof *j);
    atomic_init(&j->owners, 2);
    atomic_init(&j->done, 0);
    j->hash = hash;
    j->n = n;
    j->nodes = xmalloc_array(n ? n : 1, sizeof *j->nodes);
    j->ball = xmalloc_array(n ? n : 1, sizeof *j->ball);
    j->inside = xcalloc(n ? n : 1, 1);
    j->lists.range = xmalloc_array(2 * (size_t)(n ? n : 1), sizeof *j->lists.range);
    j->lists.index = xmalloc_array(exact->index_count ? exact->index_count : 1, sizeof(uint32_t));
    memcpy(j->nodes, nodes, (size_t)n * sizeof *nodes);
    memcpy(j->ball, ball, (size_t)n * sizeof *ball);
    memcpy(j->lists.range, exact->range, 2 * (size_t)n * sizeof *exact->range);
    memcpy(j->lists.index, exact->index, exact->index_count * sizeof(uint32_t));
    j->lists.index_count = exact->index_count;
    j->lists.entries = exact->entries;
    j->lists.nodes = n;
    j->lists.max_count = exact->max_count;
    j->threshold = threshold;
    j->field = field;
    pthread_t t;
    pthread_attr_t at;
    int ok = pthread_attr_init(&at) == 0;
    ok = ok && pthread_attr_setdetachstate(&at, PTHREAD_CREATE_DETACHED) == 0;
    ok = ok && pthread_create(&t, &at, job_main, j) == 0;
    pthread_attr_destroy(&at);
    if (!ok) {
        /* no thread: prove here, as without a job (slow, but right) */
        job_prove(j);
        atomic_store_explicit(&j->owners, 1, memory_order_relaxed); /* the renderer's alone */
    }
    return j;
}

int rc_cull_job_poll(rc_cull_job *j, uint64_t hash, uint8_t *inside, uint32_t *count)
{
    if (j->hash != hash)
        return -1;
    /* pairs with the release store in job_main */
    if (!atomic_load_explicit(&j->done, memory_order_acquire))
        return 0;
    memcpy(inside, j->inside, j->n);
    *count = j->count;
    return 1;
}

int rc_cull_job_ended(const rc_cull_job *j)
{
    /* pairs with the release store in job_prove */
    return atomic_load_explicit(&((rc_cull_job *)j)->done, memory_order_acquire);
}

void rc_cull_job_abandon(rc_cull_job *j)
{
    if (j)
        job_release(j);
}
