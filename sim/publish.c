/* publish.c: validated frames to the ring and the dump (contract in publish.h).
 *
 * Order matters: fill, validate, encode, then publish. The ring gets the wire bytes through
 * ring_writer_publish (a copy into the slot); the dump appends the same bytes. Nothing that
 * failed frame_validate ever leaves this file, so a NaN state cannot reach a viewer.
 *
 * Before the first frame the static scene (the tank and the obstacles, common/wire/geom.h) goes
 * once into the ring's header page and into the dump's scene record, so viewers can draw
 * it around the fluid. */
#include "publish.h"

#include "frame_fill.h"
#include "xalloc.h"

#include <geom.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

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

int sph_publisher_publish(sph_publisher *p, const sph_world *w, uint32_t *bad_node)
{
    if (!p->scene_done) {
        int src = sph_publisher_publish_scene(p, w);
        if (src)
            return src;
    }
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

void sph_publisher_heartbeat(sph_publisher *p)
{
    if (p)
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
