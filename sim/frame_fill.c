/* frame_fill.c: world -> frame, with the R and T choice explained in frame_fill.h.
 * The frame is validated after filling, so a NaN anywhere in the state is caught here even
 * if the step's own checks were bypassed (a test pokes a NaN in between). */
#include "frame_fill.h"

#include "bc_assert.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sph_frame_params(float spacing, float *radius, float *threshold)
{
    *radius = SPH_FRAME_RADIUS_FACTOR * spacing;
    *threshold = SPH_FRAME_THRESHOLD;
}

static const struct {
    const char *name;
    uint32_t bit;
} field_names[] = {
    {FRAME_ARRAY_VELOCITY, SPH_FIELD_VELOCITY},
    {FRAME_ARRAY_DENSITY, SPH_FIELD_DENSITY},
    {FRAME_ARRAY_PRESSURE, SPH_FIELD_PRESSURE},
    {FRAME_ARRAY_ANISO, SPH_FIELD_ANISO},
};

int sph_fields_parse(const char *list, uint32_t *fields, char *bad, size_t badlen)
{
    uint32_t m = 0;
    const char *p = list;
    for (;;) {
        size_t n = strcspn(p, ",");
        uint32_t bit = 0;
        if (n == 4 && !strncmp(p, "none", 4))
            bit = 0;
        else if (n == 3 && !strncmp(p, "all", 3))
            bit = SPH_FIELDS_DEFAULT;
        else {
            for (size_t k = 0; k < sizeof field_names / sizeof field_names[0]; k++)
                if (strlen(field_names[k].name) == n && !strncmp(p, field_names[k].name, n))
                    bit = field_names[k].bit;
            if (!bit) {
                snprintf(bad, badlen, "%.*s", (int)n, p);
                return -EINVAL;
            }
        }
        m |= bit;
        if (!p[n])
            break;
        p += n + 1;
    }
    *fields = m;
    return 0;
}

int sph_frame_fill(frame *f, const sph_world *w, uint64_t seq, uint32_t fields, uint32_t *bad_node)
{
    return sph_frame_fill_aniso(f, w, seq, fields, NULL, NULL, bad_node);
}

/* The fluid's kernels into the frame's "aniso" array (and, with centre smoothing, its node
 * centres). The wall and obstacle particles count as neighbours: water against a wall has a
 * full neighbourhood and keeps a round kernel there, so the surface meets the wall instead of
 * pulling away from it as at a free surface (measured: docs/simulator.md). The simulator's
 * lists (radius h + skin) are shorter than the anisotropy radius, so aniso_compute bins the
 * particles in its own grid: one pass at publish time, not per step. */
static void fill_aniso(frame *f, const sph_world *w, float radius, const aniso_params *ap,
                       aniso_stats *stats)
{
    aniso_params p;
    if (ap)
        p = *ap;
    else {
        aniso_params_default(&p);
        p.threads = sph_pool_threads(w->pool);
    }
    float *g;
    BC_ASSERT(frame_array_add(f, FRAME_ARRAY_ANISO, "1/m", 6, &g) == 0);
    float *c = p.lambda > 0.0f ? xmalloc_array(w->n, 3 * sizeof *c) : NULL;
    aniso_stats st;
    /* parameters checked by the caller (aniso_params_check); positions finite (the step's
     * checks, and frame_validate below catches what got past them) */
    if (aniso_compute(&p, w->x, 3, w->n, w->n + w->nb, radius, NULL, NULL, 0.0f, g, c, &st) != 0) {
        aniso_params_default(&p);
        BC_ASSERT(aniso_compute(&p, w->x, 3, w->n, w->n + w->nb, radius, NULL, NULL, 0.0f, g, c,
                                &st) == 0);
    }
    if (c)
        for (uint32_t i = 0; i < w->n; i++) {
            f->nodes[i].x = c[3 * (size_t)i];
            f->nodes[i].y = c[3 * (size_t)i + 1];
            f->nodes[i].z = c[3 * (size_t)i + 2];
        }
    free(c);
    if (stats)
        *stats = st;
}

int sph_frame_fill_aniso(frame *f, const sph_world *w, uint64_t seq, uint32_t fields,
                         const aniso_params *ap, aniso_stats *stats, uint32_t *bad_node)
{
    frame_reserve(f, w->n);
    BC_ASSERT(f->capacity >= w->n && f->nodes);
    float radius, threshold;
    sph_frame_params(w->params.spacing, &radius, &threshold);
    frame_header *h = &f->hdr;
    h->version = FRAME_VERSION;
    h->seq = seq;
    h->step = w->step;
    h->time = w->time;
    h->node_count = w->n;
    h->threshold = threshold;
    h->radius = radius;
    h->strength = 1.0f;
    for (int a = 0; a < 3; a++) {
        h->bounds_min[a] = w->tank.min[a];
        h->bounds_max[a] = w->tank.max[a];
    }
    for (uint32_t i = 0; i < w->n; i++) {
        const float *x = w->x + 3 * (size_t)i;
        f->nodes[i] = (frame_node){x[0], x[1], x[2], radius};
    }
    float *vel = NULL, *rho = NULL, *p = NULL;
    /* the names and units are fixed and allowed: frame_array_add cannot refuse them */
    if (fields & SPH_FIELD_VELOCITY)
        BC_ASSERT(frame_array_add(f, FRAME_ARRAY_VELOCITY, "m/s", 3, &vel) == 0);
    else
        frame_array_remove(f, FRAME_ARRAY_VELOCITY);
    if (fields & SPH_FIELD_DENSITY)
        BC_ASSERT(frame_array_add(f, FRAME_ARRAY_DENSITY, "kg/m^3", 1, &rho) == 0);
    else
        frame_array_remove(f, FRAME_ARRAY_DENSITY);
    if (fields & SPH_FIELD_PRESSURE)
        BC_ASSERT(frame_array_add(f, FRAME_ARRAY_PRESSURE, "Pa", 1, &p) == 0);
    else
        frame_array_remove(f, FRAME_ARRAY_PRESSURE);
    if (vel)
        memcpy(vel, w->v, (size_t)w->n * 3 * sizeof *vel);
    if (rho)
        memcpy(rho, w->rho, (size_t)w->n * sizeof *rho);
    if (p)
        memcpy(p, w->p, (size_t)w->n * sizeof *p);
    if (fields & SPH_FIELD_ANISO)
        fill_aniso(f, w, radius, ap, stats);
    else
        frame_array_remove(f, FRAME_ARRAY_ANISO);
    return frame_validate(f, bad_node);
}
