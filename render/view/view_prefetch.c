/* view_prefetch.c: a replay's next frame, read and made a scene on a thread of its own.
 *
 * The idea: while the main thread draws frame N (GL work, on which llvmpipe's threads do
 * not keep both cores busy), one worker reads frame N+1 from the dump, checks its CRC,
 * decodes and validates it (dump_reader_frame -> frame_decode) and builds the node set the
 * renderer takes (core_nodeset_from_frame, with the kernels' reach in the bounds) and
 * counts its term lists against --max-memory. The main thread then only swaps buffers.
 * The worker starts once frame N's CPU preparation is done (view_prefetch_start, called
 * from the renderer's rc_set_prepared hook): beside the preparation, even at nice 10, it
 * slowed every piece of it, the one-thread ones too (docs/raycast-aniso-fill.md, "Tenth
 * round").
 *
 * Invariants:
 *  - one frame ahead, never more: one job slot; a request waits for the worker to be idle;
 *  - while the worker runs, only it touches the dump reader, the job's frame and node set;
 *    the main thread waits for the job to finish before it reads any of them (one mutex
 *    and one condition variable pair every hand-over);
 *  - nothing the user sees is decided on the worker: it prints nothing; its results (the
 *    reader's return code and error text, the node set's code, the lists' verdict and
 *    message) are handed back and the main thread prints and acts as it did without it;
 *  - a result is used only for the frame asked for and for the same key (the quantity to
 *    colour by, the field, the surface) it was built with; else the frame itself is kept
 *    (its bytes do not depend on the key) and the rest is done again on the main thread;
 *  - the worker blocks every signal, so SIGINT/SIGTERM reach the main thread as before;
 *    destroy joins it (after at most the frame in flight: the lists' count polls view_stop).
 */
#include "view_prefetch.h"

#include "xalloc.h"

#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#define VIEW_PREFETCH_NICE 10

enum { PF_IDLE, PF_BUSY, PF_DONE };

struct view_prefetch {
    dump_reader *dr;
    const view_config *cfg;
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int started, quit, state;
    int off;    /* BLOBCAST_VIEW_READ_AHEAD=0: no worker, every frame read when asked for */
    int early;  /* BLOBCAST_VIEW_READ_AHEAD=early: a request starts the job at once */
    uint64_t k; /* the job's frame index */
    /* a request not yet started (view_prefetch_start); main thread only */
    int pending;
    uint64_t pending_k;
    view_fetch_key pending_key;
    view_fetch job;
};

/* Fills j for frame k: the frame, then (unless mesh_out) its node set and the lists' verdict
 * for j->key. Runs on the worker or, for a frame not prefetched, on the caller. */
static void fetch_run(dump_reader *dr, const view_config *cfg, uint64_t k, view_fetch *j)
{
    char msg[256];
    j->rc = dump_reader_frame(dr, k, j->f);
    snprintf(j->err, sizeof j->err, "%s", dump_reader_error(dr));
    j->nodes_rc = VIEW_FETCH_NOT_DONE;
    j->lists = VIEW_FETCH_NOT_DONE;
    j->lists_msg[0] = 0;
    if (j->rc || cfg->mesh_out ||
        view_frame_over_memory(cfg, j->f->hdr.node_count, msg, sizeof msg))
        return;
    memcpy(j->check->colour_by, j->key.colour_by, sizeof j->check->colour_by);
    j->nodes_rc = core_nodeset_from_frame(j->check, j->f);
    if (j->nodes_rc)
        return;
    j->check->field = j->key.field;
    /* the lists are counted only where the surface leaves the node set as built (the
     * frame's kernels drawn, or spheres of a frame without them), as take_frame would */
    if ((j->key.surface == VIEW_SURFACE_ANISO) == (j->check->has_aniso != 0))
        j->lists = view_lists_over_memory(cfg, j->check, j->lists_msg, sizeof j->lists_msg);
}

static void *worker(void *arg)
{
    view_prefetch *p = arg;
    /* below the frame's own threads (the main thread, llvmpipe's): on two busy cores the
     * read ahead takes the time they leave, and never lengthens the frame being drawn
     * (Linux: a nice value per thread; where it fails the worker runs as the others) */
    errno = 0;
    int nice_now = getpriority(PRIO_PROCESS, 0);
    if (errno == 0)
        setpriority(PRIO_PROCESS, (id_t)syscall(SYS_gettid), nice_now + VIEW_PREFETCH_NICE);
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->quit && p->state != PF_BUSY)
            pthread_cond_wait(&p->cv, &p->mu);
        if (p->quit)
            break;
        uint64_t k = p->k;
        pthread_mutex_unlock(&p->mu);
        fetch_run(p->dr, p->cfg, k, &p->job);
        pthread_mutex_lock(&p->mu);
        p->state = PF_DONE;
        pthread_cond_broadcast(&p->cv); /* pairs with the wait in wait_idle */
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

view_prefetch *view_prefetch_create(dump_reader *dr, const view_config *cfg)
{
    view_prefetch *p = xcalloc(1, sizeof *p);
    p->dr = dr;
    p->cfg = cfg;
    /* a measurement switch only (bench/million.sh --read-ahead off): the preparation timed
     * without the next frame's read beside it; the frames and messages are the same */
    const char *ra = getenv("BLOBCAST_VIEW_READ_AHEAD");
    p->off = ra && strcmp(ra, "0") == 0;
    p->early = ra && strcmp(ra, "early") == 0;
    p->job.f = frame_create(1024);
    p->job.check = core_nodeset_create();
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    return p;
}

/* Waits until no job runs (p->mu held on return: the caller unlocks). */
static void wait_idle(view_prefetch *p)
{
    pthread_mutex_lock(&p->mu);
    while (p->state == PF_BUSY)
        pthread_cond_wait(&p->cv, &p->mu);
}

static int key_same(const view_fetch_key *a, const view_fetch_key *b)
{
    return a->field == b->field && a->surface == b->surface &&
           strncmp(a->colour_by, b->colour_by, sizeof a->colour_by) == 0;
}

static void swap_out(view_fetch *job, view_fetch *out)
{
    view_fetch t = *out;
    *out = *job;
    job->f = t.f;
    job->check = t.check;
}

void view_prefetch_take(view_prefetch *p, uint64_t k, const view_fetch_key *key, view_fetch *out)
{
    p->pending = 0; /* never started: read below, on the caller */
    wait_idle(p);
    int have = p->state == PF_DONE && p->k == k;
    p->state = PF_IDLE;
    pthread_mutex_unlock(&p->mu);
    if (have) {
        swap_out(&p->job, out);
        if (!key_same(&out->key, key)) { /* the frame holds; the rest is done again */
            out->nodes_rc = VIEW_FETCH_NOT_DONE;
            out->lists = VIEW_FETCH_NOT_DONE;
        }
        out->key = *key;
        return;
    }
    out->key = *key;
    fetch_run(p->dr, p->cfg, k, out);
}

/* Starts frame k for key on the worker (after any job in flight). */
static void job_start(view_prefetch *p, uint64_t k, const view_fetch_key *key)
{
    wait_idle(p);
    if (!p->started) {
        /* the worker takes no signal: they go to the main thread, as without it */
        sigset_t all, old;
        sigfillset(&all);
        pthread_sigmask(SIG_SETMASK, &all, &old);
        if (pthread_create(&p->th, NULL, worker, p) == 0)
            p->started = 1;
        pthread_sigmask(SIG_SETMASK, &old, NULL);
        if (!p->started) { /* no thread: every frame is read when it is asked for */
            pthread_mutex_unlock(&p->mu);
            return;
        }
    }
    p->k = k;
    p->job.key = *key;
    p->state = PF_BUSY;
    pthread_cond_broadcast(&p->cv); /* pairs with the worker's wait */
    pthread_mutex_unlock(&p->mu);
}

void view_prefetch_request(view_prefetch *p, uint64_t k, const view_fetch_key *key)
{
    if (p->off)
        return; /* take reads the frame on the caller's thread */
    if (p->early) {
        job_start(p, k, key);
        return;
    }
    p->pending = 1;
    p->pending_k = k;
    p->pending_key = *key;
}

int view_prefetch_start(view_prefetch *p)
{
    if (!p || !p->pending)
        return 0;
    p->pending = 0;
    job_start(p, p->pending_k, &p->pending_key);
    return 1;
}

void view_prefetch_destroy(view_prefetch *p)
{
    if (!p)
        return;
    if (p->started) {
        pthread_mutex_lock(&p->mu);
        p->quit = 1;
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
        pthread_join(p->th, NULL); /* after the job in flight, if any */
    }
    pthread_cond_destroy(&p->cv);
    pthread_mutex_destroy(&p->mu);
    frame_destroy(p->job.f);
    core_nodeset_destroy(p->job.check);
    free(p);
}
