/* publish.c: validated frames to the ring and the dump (contract in publish.h).
 *
 * Order matters: fill, validate, encode, then publish. The ring gets the wire bytes through
 * ring_writer_publish (a copy into the slot); the dump appends the same bytes. Nothing that
 * failed frame_validate ever leaves this file, so a NaN state cannot reach a viewer.
 *
 * Before the first frame the static scene (the tank and the obstacles, common/wire/geom.h) goes
 * once into the ring's header page and into the dump's scene record, so viewers can draw
 * it around the fluid.
 *
 * On a thread (sph_publisher_set_thread): the kernels of a frame cost the main job's one
 * simulator thread about as much as half a step (docs/viewer-live.md, "Tenth round"), and the
 * other core often waits for frames. So the caller's publish copies the state the frame reads
 * (positions of every particle, the fluid's velocity, density and pressure, the step and time)
 * into the publisher and returns; a second thread fills, validates, encodes and sends it, as
 * the caller would have. One frame at most is in flight: the next publish first waits for it,
 * so no frame is dropped and the frames are those of the same run without the thread, byte
 * for byte. Its outcome comes back from the next publish or from sph_publisher_flush. While a
 * frame is in flight the thread owns the ring writer, and the caller's heartbeat is skipped
 * (the frame itself beats). */
#include "publish.h"

#include "frame_fill.h"
#include "xalloc.h"

#include <geom.h>

#include <errno.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* The frame handed to the publishing thread: a copy of what sph_frame_fill_aniso reads. */
typedef struct pub_snapshot {
    sph_world w; /* the world's scalars; x, v, rho, p point at the copies below */
    float *x, *v, *rho, *p;
    size_t cap_x, cap_v, cap_rho, cap_p; /* floats each copy holds */
} pub_snapshot;

/* The publishing thread and its one frame (mu guards busy, quit, rc, bad, step). */
typedef struct pub_thread {
    pthread_t tid;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int busy; /* a frame handed over and not yet out */
    int quit;
    int rc; /* the outcome of the last frame not yet reported, and its node */
    uint32_t bad;
    pub_snapshot snap;
} pub_thread;

struct sph_publisher {
    ring_writer *ring;
    dump_writer *dump;
    frame *f;
    unsigned char *buf;
    size_t cap;
    uint64_t seq;
    uint64_t rejected;
    uint32_t fields;
    int have_aniso;
    aniso_params aniso;
    aniso_stats aniso_stats;
    int scene_done;
    pub_thread *th; /* NULL: publish on the caller's thread */
    uint64_t failed_step;
};

/* The dump reports a failed write as DUMP_E_IO; the cause (ENOSPC on a full disk, EIO...)
 * is still in errno right after the call, and it is what a user needs to read. */
static int dump_cause(int rc, int err)
{
    return rc == DUMP_E_IO && err > 0 ? -err : rc;
}

int sph_publisher_create(sph_publisher **out, const char *ring_name, const char *record_path,
                         const dump_meta *meta, uint32_t max_nodes)
{
    const char *what;
    return sph_publisher_open(out, ring_name, record_path, meta, max_nodes, &what);
}

int sph_publisher_open(sph_publisher **out, const char *ring_name, const char *record_path,
                       const dump_meta *meta, uint32_t max_nodes, const char **what)
{
    *out = NULL;
    *what = "ring";
    sph_publisher *p = xcalloc(1, sizeof *p);
    p->f = frame_create(max_nodes);
    p->fields = SPH_FIELDS_DEFAULT;
    p->cap = frame_wire_size(max_nodes, SPH_FRAME_MAX_ARRAYS, SPH_FRAME_MAX_FLOATS);
    p->buf = xmalloc(p->cap);
    int rc = 0;
    if (ring_name) {
        ring_writer_opts opts = {0};
        opts.max_payload = p->cap;
        rc = ring_writer_create(&p->ring, ring_name, &opts);
    }
    if (!rc && record_path) {
        *what = "recording";
        errno = 0;
        rc = dump_writer_open(&p->dump, record_path, meta);
        rc = dump_cause(rc, errno);
    }
    if (rc) {
        sph_publisher_close(p);
        return rc;
    }
    *out = p;
    return 0;
}

void sph_publisher_set_fields(sph_publisher *p, uint32_t fields)
{
    p->fields = fields;
}

void sph_publisher_set_aniso(sph_publisher *p, const aniso_params *ap)
{
    p->aniso = *ap;
    p->have_aniso = 1;
}

aniso_stats sph_publisher_aniso_stats(const sph_publisher *p)
{
    return p->aniso_stats;
}

int sph_publisher_publish_scene(sph_publisher *p, const sph_world *w)
{
    geom_stage g;
    geom_stage_init(&g);
    geom_set_tank(&g, w->tank.min, w->tank.max);
    for (uint32_t i = 0; i < w->obstacle_count && i < GEOM_MAX_SHAPES; i++) {
        const geom_shape *o = &w->obstacles[i];
        if (o->kind == GEOM_SPHERE)
            geom_add_sphere(&g, o->a, o->b[0]);
        else
            geom_add_box(&g, o->a, o->b);
    }
    unsigned char buf[GEOM_WIRE_MAX];
    long len = geom_encode(&g, buf, sizeof buf);
    if (len < 0)
        return (int)len;
    int rc = p->ring ? ring_writer_set_scene(p->ring, buf, (size_t)len) : 0;
    if (!rc && p->dump)
        rc = dump_writer_set_scene(p->dump, buf, (size_t)len);
    if (!rc)
        p->scene_done = 1;
    return rc;
}

/* Fill, validate, encode, send: on the caller's thread, or on the publishing thread with
 * the snapshot (which then owns everything this touches but w). */
static int publish_now(sph_publisher *p, const sph_world *w, uint32_t *bad_node)
{
    p->failed_step = w->step; /* read only after a failure (with the thread: after the wait) */
    int rc = sph_frame_fill_aniso(p->f, w, p->seq, p->fields, p->have_aniso ? &p->aniso : NULL,
                                  &p->aniso_stats, bad_node);
    if (rc) {
        p->rejected++;
        return rc;
    }
    size_t need = frame_encoded_size(p->f);
    if (need > p->cap) {
        p->cap = need;
        p->buf = xrealloc(p->buf, need);
    }
    long len = frame_encode(p->f, p->buf, p->cap);
    if (len < 0)
        return (int)len;
    if (p->ring) {
        uint64_t seq;
        rc = ring_writer_publish(p->ring, p->buf, (size_t)len, &seq);
        if (rc)
            return rc;
    }
    if (p->dump) {
        errno = 0;
        rc = dump_writer_append(p->dump, p->buf, (size_t)len, p->seq, w->time);
        if (rc)
            return dump_cause(rc, errno);
    }
    p->seq++;
    return 0;
}

static void *thread_main(void *arg)
{
    sph_publisher *p = arg;
    pub_thread *t = p->th;
    pthread_mutex_lock(&t->mu);
    for (;;) {
        while (!t->busy && !t->quit)
            pthread_cond_wait(&t->cv, &t->mu);
        if (!t->busy)
            break; /* quit with nothing in flight */
        pthread_mutex_unlock(&t->mu);
        uint32_t bad = 0;
        int rc = publish_now(p, &t->snap.w, &bad);
        pthread_mutex_lock(&t->mu);
        t->rc = rc, t->bad = bad;
        t->busy = 0;
        pthread_cond_broadcast(&t->cv);
    }
    pthread_mutex_unlock(&t->mu);
    return NULL;
}

int sph_publisher_set_thread(sph_publisher *p)
{
    if (p->th)
        return 0;
    pub_thread *t = xcalloc(1, sizeof *t);
    pthread_mutex_init(&t->mu, NULL);
    pthread_cond_init(&t->cv, NULL);
    p->th = t;
    int rc = pthread_create(&t->tid, NULL, thread_main, p);
    if (rc) {
        pthread_cond_destroy(&t->cv);
        pthread_mutex_destroy(&t->mu);
        free(t);
        p->th = NULL;
        return -rc;
    }
    return 0;
}

/* Waits for the frame in flight; returns its outcome (once) and the node at fault. */
static int thread_wait(pub_thread *t, uint32_t *bad_node)
{
    pthread_mutex_lock(&t->mu);
    while (t->busy)
        pthread_cond_wait(&t->cv, &t->mu);
    int rc = t->rc;
    if (rc)
        *bad_node = t->bad;
    t->rc = 0;
    pthread_mutex_unlock(&t->mu);
    return rc;
}

static float *copy_into(float *dst, size_t *cap, const float *src, size_t count)
{
    if (count > *cap) {
        free(dst);
        dst = xmalloc_array(count, sizeof *dst);
        *cap = count;
    }
    memcpy(dst, src, count * sizeof *dst);
    return dst;
}

/* What the frame reads, into the snapshot (the thread is idle): every particle's position
 * (the kernels count the walls as neighbours, and a gate moves), the fluid's arrays. */
static void snapshot_take(pub_snapshot *s, const sph_world *w)
{
    size_t all = (size_t)w->n + w->nb, n = w->n;
    s->x = copy_into(s->x, &s->cap_x, w->x, 3 * all);
    s->v = copy_into(s->v, &s->cap_v, w->v, 3 * n);
    s->rho = copy_into(s->rho, &s->cap_rho, w->rho, n);
    s->p = copy_into(s->p, &s->cap_p, w->p, n);
    s->w = *w;
    s->w.x = s->x, s->w.v = s->v, s->w.rho = s->rho, s->w.p = s->p;
}

int sph_publisher_publish(sph_publisher *p, const sph_world *w, uint32_t *bad_node)
{
    if (!p->scene_done) {
        int src = sph_publisher_publish_scene(p, w);
        if (src) {
            p->failed_step = w->step;
            return src;
        }
    }
    pub_thread *t = p->th;
    if (!t)
        return publish_now(p, w, bad_node);
    int rc = thread_wait(t, bad_node);
    if (rc)
        return rc; /* the frame before this one failed: this one is not published */
    snapshot_take(&t->snap, w);
    pthread_mutex_lock(&t->mu);
    t->busy = 1;
    pthread_cond_broadcast(&t->cv);
    pthread_mutex_unlock(&t->mu);
    return 0;
}

int sph_publisher_flush(sph_publisher *p, uint32_t *bad_node)
{
    return p && p->th ? thread_wait(p->th, bad_node) : 0;
}

uint64_t sph_publisher_failed_step(const sph_publisher *p)
{
    return p->failed_step;
}

void sph_publisher_heartbeat(sph_publisher *p)
{
    if (!p)
        return;
    pub_thread *t = p->th;
    if (t) {
        pthread_mutex_lock(&t->mu);
        int busy = t->busy;
        pthread_mutex_unlock(&t->mu);
        if (busy)
            return; /* the thread holds the ring writer; the frame it sends beats */
    }
    ring_writer_heartbeat(p->ring); /* NULL ring: a no-op */
}

uint64_t sph_publisher_published(const sph_publisher *p)
{
    return p->seq;
}

uint64_t sph_publisher_rejected(const sph_publisher *p)
{
    return p->rejected;
}

int sph_publisher_close(sph_publisher *p)
{
    if (!p)
        return 0;
    pub_thread *t = p->th;
    if (t) {
        pthread_mutex_lock(&t->mu);
        t->quit = 1; /* a frame in flight is sent first */
        pthread_cond_broadcast(&t->cv);
        pthread_mutex_unlock(&t->mu);
        pthread_join(t->tid, NULL);
        pthread_cond_destroy(&t->cv);
        pthread_mutex_destroy(&t->mu);
        free(t->snap.x), free(t->snap.v), free(t->snap.rho), free(t->snap.p);
        free(t);
    }
    errno = 0;
    int rc = dump_cause(dump_writer_close(p->dump), errno);
    ring_writer_destroy(p->ring);
    frame_destroy(p->f);
    free(p->buf);
    free(p);
    return rc;
}

int sph_publisher_frame_error(int err)
{
    return bc_error_module(err) == BC_ERR_FRAME;
}

const char *sph_publisher_strerror(int err)
{
    switch (bc_error_module(err)) {
    case BC_ERR_FRAME:
        return frame_strerror(err);
    case BC_ERR_DUMP:
        return dump_strerror(err);
    case BC_ERR_GEOM:
        return geom_strerror(err);
    default:
        return err < 0 && err > -BC_ERRNO_MAX ? strerror(-err) : ring_strerror(err);
    }
}
