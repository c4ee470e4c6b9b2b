/* rc_test_util.h: shared by the ray caster's tests and its benchmark: deterministic scenes
 * (the poster's 100-node cluster, a jittered fluid-like lattice block), a headless context,
 * and the comparison of a GL image against the CPU reference (DESIGN.md 3's metrics). */
#ifndef BLOBCAST_RC_TEST_UTIL_H
#define BLOBCAST_RC_TEST_UTIL_H

#include "camera.h"
#include "cpuref.h"
#include "glctx.h"
#include "raycast.h"
#include "nodeset.h"
#include "xalloc.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rct_state = 88172645463325252ull;
static inline double rct_rand(void) /* xorshift64, uniform in [0, 1) */
{
    rct_state ^= rct_state << 13;
    rct_state ^= rct_state >> 7;
    rct_state ^= rct_state << 17;
    return (double)(rct_state >> 11) * (1.0 / 9007199254740992.0);
}

/* The poster's cluster (DESIGN.md 7): n nodes uniform in the unit ball, R 0.45, T 0.3. */
static inline void rct_poster(rc_scene *s, uint32_t n, uint64_t seed)
{
    rct_state = seed ? seed : 1;
    rc_scene_clear(s);
    s->threshold = 0.3f;
    s->field = RC_FIELD_BOUNDED;
    while (s->count < n) {
        double x = rct_rand() * 2 - 1, y = rct_rand() * 2 - 1, z = rct_rand() * 2 - 1;
        if (x * x + y * y + z * z <= 1.0)
            rc_scene_add(s, (float)x, (float)y, (float)z, 0.45f, 1.0f, (float)(x + y));
    }
}

/* A fluid-like block: nx*ny*nz nodes on a lattice of spacing h, jittered by 0.2 h, support
 * radius 2 h (about 30 neighbours), T 0.3: what an SPH frame of a resting block looks like. */
static inline void rct_block(rc_scene *s, int nx, int ny, int nz, double h, uint64_t seed)
{
    rct_state = seed ? seed : 1;
    rc_scene_clear(s);
    s->threshold = 0.3f;
    s->field = RC_FIELD_BOUNDED;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                double x = (i - 0.5 * (nx - 1)) * h + (rct_rand() - 0.5) * 0.4 * h;
                double y = (j - 0.5 * (ny - 1)) * h + (rct_rand() - 0.5) * 0.4 * h;
                double z = (k - 0.5 * (nz - 1)) * h + (rct_rand() - 0.5) * 0.4 * h;
                rc_scene_add(s, (float)x, (float)y, (float)z, (float)(2 * h), 1.0f,
                             (float)rct_rand());
            }
}

static inline void rct_camera(rc_camera *c, const rc_scene *s, int w, int h)
{
    memset(c, 0, sizeof *c);
    c->width = w;
    c->height = h;
    c->fov_deg = 40;
    c->up[1] = 1;
    rc_camera_frame_bounds(c, s->bounds_min, s->bounds_max);
}

/* The ray through pixel (i, j)'s centre against the sphere around node n: tc = t of the
 * closest approach to its centre, b2 = squared distance there (roots tc -+ sqrt(rho^2 - b2)). */
static inline void rct_ray_sphere(const rc_camera *c, int i, int j, const rc_node *n, double *tc,
                                  double *b2)
{
    double o3[3], d[3];
    rc_camera_ray(c, i + 0.5, j + 0.5, o3, d);
    double op[3] = {n->x - o3[0], n->y - o3[1], n->z - o3[2]};
    *tc = op[0] * d[0] + op[1] * d[1] + op[2] * d[2];
    *b2 = op[0] * op[0] + op[1] * op[1] + op[2] * op[2] - *tc * *tc;
}

/* Creates a headless EGL context; 0 or the glctx error (message in err). */
static inline int rct_context(glctx **c, int w, int h, char *err, size_t errlen)
{
    glctx_opts o = {.backend = GLCTX_EGL, .width = w, .height = h, .title = "rc test"};
    return glctx_create(c, &o, err, errlen);
}

#ifdef BLOBCAST_TESTS_CHECK_H /* tests only: the benchmarks include this file without check.h */
/* The start of every ray-caster test: a headless context and a renderer. Skips (77), saying
 * why, only when no GL context can be made at all; returns NULL, with the failure counted,
 * when the renderer cannot be created. */
static inline rc_renderer *rct_setup(glctx **ctx, int w, int h)
{
    char err[256];
    if (rct_context(ctx, w, h, err, sizeof err) != 0) {
        char why[400];
        snprintf(why, sizeof why, "no GL context can be made here: %s", err);
        test_skip(why);
    }
    rc_renderer *r = NULL;
    int rc = rc_renderer_create(&r, err, sizeof err);
    CHECK(rc == 0, "rc_renderer_create: expected 0, got %d (%s)", rc, err);
    return rc ? NULL : r;
}
#endif

typedef struct rct_metrics {
    double coverage_pct;            /* pixels hit in one image only, % of all pixels */
    double coverage_pct_unamb;      /* the same, ambiguous reference pixels excluded */
    double depth_rms, depth_max;    /* over pixels both hit, units of R_min */
    double normal_mean, normal_max; /* degrees */
    long both, mismatch, mismatch_unamb, nan;
} rct_metrics;

static inline rct_metrics rct_compare(const rc_cpuref_image *ref, const float *depth,
                                      const float *normal, const uint8_t *mask)
{
    rct_metrics m;
    memset(&m, 0, sizeof m);
    size_t np = (size_t)ref->width * ref->height;
    double se = 0.0, ne = 0.0;
    for (size_t i = 0; i < np; i++) {
        if (isnan(depth[i]) || isnan(normal[3 * i]) || isnan(normal[3 * i + 1]) ||
            isnan(normal[3 * i + 2]))
            m.nan++;
        int a = ref->mask[i] != 0, b = mask[i] != 0;
        if (a != b) {
            m.mismatch++;
            if (!ref->ambiguous[i])
                m.mismatch_unamb++;
            continue;
        }
        if (!a)
            continue;
        m.both++;
        double e = fabs(depth[i] - ref->depth[i]) / ref->r_min;
        se += e * e;
        m.depth_max = e > m.depth_max ? e : m.depth_max;
        double dot = 0.0, l = 0.0;
        for (int k = 0; k < 3; k++) {
            dot += normal[3 * i + k] * ref->normal[3 * i + k];
            l += normal[3 * i + k] * normal[3 * i + k];
        }
        double c = l > 0 ? dot / sqrt(l) : -1.0;
        c = c > 1 ? 1 : (c < -1 ? -1 : c);
        double ang = acos(c) * 180.0 / M_PI;
        ne += ang;
        m.normal_max = ang > m.normal_max ? ang : m.normal_max;
    }
    m.coverage_pct = 100.0 * m.mismatch / (double)np;
    m.coverage_pct_unamb = 100.0 * m.mismatch_unamb / (double)np;
    m.depth_rms = m.both ? sqrt(se / m.both) : 0.0;
    m.normal_mean = m.both ? ne / m.both : 0.0;
    return m;
}

/* Renders with the GL ray caster and reads all buffers (xmalloc'd into the out pointers). */
static inline int rct_render_read(rc_renderer *r, const rc_scene *s, const rc_camera *c,
                                  const rc_opts *o, rc_stats *st, float **depth, float **normal,
                                  uint8_t **mask)
{
    size_t np = (size_t)c->width * c->height;
    *depth = xmalloc_array(np, sizeof **depth);
    *normal = xmalloc_array(np * 3, sizeof **normal);
    *mask = xmalloc_array(np, 1);
    int rc = rc_render(r, s, c, o, st);
    if (rc)
        return rc;
    return rc_read(r, NULL, *depth, *normal, *mask);
}

#endif
