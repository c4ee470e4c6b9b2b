/* rc_demand.c: the exact lists on demand (rc_set_lists_on_demand; docs/raycast-aniso-fill.md,
 * "The 1M preparation, ninth round").
 *
 * The tiles' walk stops at a pixel's first crossing and the exit walk looks only at the back,
 * so a frame reads few of its balls' lists: 4 % of them on the 1M replay frame, 11 % on the
 * 100k sheet. With lists on demand a new scene builds only the lists of a guess, and every
 * other node's range is (0, 0), which no built list has (a list always holds its own node).
 * Every range a pass reads sets its node's bit in a buffer (rc_solve.glsl, RC_TOUCH); after
 * the passes the CPU reads the bits back. A bit whose node has no list means that some pixel
 * was solved with an empty list: those lists are added and the whole cast runs again, until
 * no read range lacks its list (from the fourth round on, every list is built). The picture
 * is then the one every list gives: each solve read the same list, built by the same code.
 *
 * The guess: the nodes whose lists the last frame read, and every node of those lists (a
 * replay's or a ring's frames keep their nodes' order; a guess
 * only decides the cost, never the picture). Without a last frame of the same node count,
 * every list. The default guess runs on a thread of its own beside the grid's one-thread
 * counting sort (rc_demand_guess_start); the build waits for it before it reads the flags
 * or overwrites the old lists the guess reads. */
#include "rc_renderer.h"

#include "bc_assert.h"
#include "gl.h"
#include "xalloc.h"

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* Rounds of added lists before every list is built (rc_demand_check). */
#define RC_DEMAND_ROUNDS 3

int rc_demand_applies(const rc_renderer *r, const rc_opts *o)
{
    return o->lists_on_demand && r->early_out && o->pixel_lists == RC_PATH_TILES &&
           o->sum == RC_SUM_EXACT && !o->cull_interior;
}

static uint8_t *want_room(rc_renderer *r, uint32_t n)
{
    if (r->want_cap < n) {
        r->want_cap = n;
        r->want = xrealloc_array(r->want, n, 1);
        r->want_add = xrealloc_array(r->want_add, n, 1);
    }
    return r->want;
}

/* How far the guess reaches past the marked nodes (rc_demand_guess): BLOBCAST_DEMAND_DILATE,
 * a measurement switch: 0 the marked nodes alone, 1 also the nodes of their lists within
 * their ball, 2 (default) every node of their lists. On the 1M replay 0 cast every frame
 * again and 1 one frame in eight, 2 none (docs/raycast-aniso-fill.md, "ninth round"). */
static int dilation(void)
{
    const char *v = getenv("BLOBCAST_DEMAND_DILATE");
    return v && (v[0] == '0' || v[0] == '1') && !v[1] ? v[0] - '0' : 2;
}

/* The default guess (reach 2) into w: the marked nodes of touch (a bit per node) and every
 * node of their lists (index, range: the last build's). Reads only these four. */
static void guess_lists(const uint32_t *touch, const uint32_t *index, const uint32_t *range,
                        uint8_t *w, uint32_t n)
{
    memset(w, 0, n);
    for (uint32_t i = 0; i < n; i++) {
        if (!(touch[i >> 5] >> (i & 31) & 1u))
            continue;
        w[i] = 1;
        const uint32_t *e = index + range[2 * i];
        uint32_t cnt = range[2 * i + 1];
        for (uint32_t k = 0; k < cnt; k++)
            w[e[k]] = 1;
    }
}

/* Whether a guess can be made for a new scene of n nodes: a last frame of n nodes, its
 * marks and its lists. */
static int guess_possible(const rc_renderer *r, uint32_t n)
{
    const rc_lists *l = &r->exact;
    return r->touch_have && r->touch_nodes == n && l->nodes == n && l->index && n != 0;
}

const uint8_t *rc_demand_guess(rc_renderer *r, uint32_t n)
{
    const rc_lists *l = &r->exact;
    if (!guess_possible(r, n))
        return NULL;
    uint8_t *w = want_room(r, n);
    int dil = dilation();
    if (dil == 2) {
        guess_lists(r->touch_prev, l->index, l->range, w, n);
        return w;
    }
    memset(w, 0, n);
    const core_node *g = r->nodes_gl; /* this scene's nodes; the lists are the last one's */
    for (uint32_t i = 0; i < n; i++) {
        if (!(r->touch_prev[i >> 5] >> (i & 31) & 1u))
            continue;
        w[i] = 1;
        const uint32_t *e = l->index + l->range[2 * i];
        uint32_t cnt = l->range[2 * i + 1];
        if (dil == 1) {
            float b2 = r->ball[i] * r->ball[i];
            for (uint32_t k = 0; k < cnt; k++) {
                uint32_t j = e[k];
                float dx = g[j].x - g[i].x, dy = g[j].y - g[i].y, dz = g[j].z - g[i].z;
                if (dx * dx + dy * dy + dz * dz < b2)
                    w[j] = 1;
            }
        }
    }
    return w;
}

/* rc_demand_guess_start's job: the old lists' pointers taken when it started (the build
 * points l->index elsewhere before it waits). */
struct rc_guess_job {
    const uint32_t *touch, *index, *range;
    uint8_t *w;
    uint32_t n;
};

static void *guess_thread(void *arg)
{
    struct rc_guess_job *j = arg;
    guess_lists(j->touch, j->index, j->range, j->w, j->n);
    return NULL;
}

static void guess_ready(void *ctx)
{
    rc_demand_guess_wait(ctx);
}

const uint8_t *rc_demand_guess_start(rc_renderer *r, uint32_t n)
{
    BC_ASSERT(!r->guess_on); /* one guess at a time: each build waits for its own */
    if (dilation() != 2 || !guess_possible(r, n))
        return rc_demand_guess(r, n);
    if (!r->guess_job)
        r->guess_job = xmalloc_array(1, sizeof *r->guess_job);
    *r->guess_job = (struct rc_guess_job){.touch = r->touch_prev,
                                          .index = r->exact.index,
                                          .range = r->exact.range,
                                          .w = want_room(r, n),
                                          .n = n};
    r->guess_on = pthread_create(&r->guess_th, NULL, guess_thread, r->guess_job) == 0;
    if (!r->guess_on) /* no thread: here */
        guess_thread(r->guess_job);
    else {
        r->exact.want_ready = guess_ready;
        r->exact.want_ctx = r;
    }
    return r->want;
}

void rc_demand_guess_wait(rc_renderer *r)
{
    if (r->guess_on)
        pthread_join(r->guess_th, NULL);
    r->guess_on = 0;
    r->exact.want_ready = NULL;
    r->exact.want_ctx = NULL;
}

void rc_demand_begin(rc_renderer *r, uint32_t n)
{
    size_t words = ((size_t)n + 31) / 32 + 1;
    if (!r->buf_touch)
        glGenBuffers(1, &r->buf_touch);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->buf_touch);
    if (r->touch_cap < words) {
        glBufferData(GL_SHADER_STORAGE_BUFFER, (GLsizeiptr)(words * 4), NULL, GL_DYNAMIC_READ);
        r->touch_cap = words;
        r->touch_prev = xrealloc_array(r->touch_prev, words, sizeof *r->touch_prev);
    }
    const uint32_t zero = 0;
    glClearBufferSubData(GL_SHADER_STORAGE_BUFFER, GL_R32UI, 0, (GLsizeiptr)(words * 4),
                         GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 13, r->buf_touch);
}

int rc_demand_check(rc_renderer *r, uint32_t n, int round)
{
    size_t words = ((size_t)n + 31) / 32 + 1;
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, r->buf_touch);
    glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, (GLsizeiptr)(words * 4), r->touch_prev);
    r->touch_nodes = n;
    r->touch_have = 1;
    uint8_t *add = (want_room(r, n), r->want_add);
    uint32_t missing = 0, read = 0;
    for (uint32_t i = 0; i < n; i++) {
        int t = r->touch_prev[i >> 5] >> (i & 31) & 1u;
        add[i] = t && r->exact.range[2 * i + 1] == 0;
        missing += add[i];
        read += t;
    }
    r->demand_read = read;
    if (!missing)
        return 0;
    r->demand_rounds++;
    r->demand_added += missing;
    int rc =
        round >= RC_DEMAND_ROUNDS ? rc_prepare_lists_again(r, NULL) : rc_prepare_lists_add(r, add);
    return rc < 0 ? rc : 1;
}
