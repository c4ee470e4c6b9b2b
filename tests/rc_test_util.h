/* rc_test_util.h: shared by the ray caster's tests and its benchmark: deterministic scenes
 * (the poster's 100-node cluster, a jittered fluid-like lattice block), a headless context,
 * and a render-and-read helper. Images are compared with the CPU reference by
 * render/core/metrics.h, the one metrics implementation of tests and benchmarks. */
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

/* The poster's cluster (docs/design.md section 6): n nodes uniform in the unit ball, R 0.45, T 0.3.
 */
static inline void rct_poster(core_nodeset *s, uint32_t n, uint64_t seed)
{
    rct_state = seed ? seed : 1;
    core_nodeset_clear(s);
    s->threshold = 0.3f;
    s->field = CORE_FIELD_BOUNDED;
    while (s->count < n) {
        double x = rct_rand() * 2 - 1, y = rct_rand() * 2 - 1, z = rct_rand() * 2 - 1;
        if (x * x + y * y + z * z <= 1.0)
            core_nodeset_add(s, (float)x, (float)y, (float)z, 0.45f, 1.0f, (float)(x + y));
    }
}

/* A fluid-like block: nx*ny*nz nodes on a lattice of spacing h, jittered by 0.2 h, support
 * radius 2 h (about 30 neighbours), T 0.3: what an SPH frame of a resting block looks like. */
static inline void rct_block(core_nodeset *s, int nx, int ny, int nz, double h, uint64_t seed)
{
    rct_state = seed ? seed : 1;
    core_nodeset_clear(s);
    s->threshold = 0.3f;
    s->field = CORE_FIELD_BOUNDED;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                double x = (i - 0.5 * (nx - 1)) * h + (rct_rand() - 0.5) * 0.4 * h;
                double y = (j - 0.5 * (ny - 1)) * h + (rct_rand() - 0.5) * 0.4 * h;
                double z = (k - 0.5 * (nz - 1)) * h + (rct_rand() - 0.5) * 0.4 * h;
                core_nodeset_add(s, (float)x, (float)y, (float)z, (float)(2 * h), 1.0f,
                                 (float)rct_rand());
            }
}

static inline void rct_camera(core_camera *c, const core_nodeset *s, int w, int h)
{
    memset(c, 0, sizeof *c);
    c->width = w;
    c->height = h;
    c->fov_deg = 40;
    c->up[1] = 1;
    core_camera_frame_bounds(c, s->bounds_min, s->bounds_max);
}

/* The ray through pixel (i, j)'s centre against the sphere around node n: tc = t of the
 * closest approach to its centre, b2 = squared distance there (roots tc -+ sqrt(rho^2 - b2)). */
static inline void rct_ray_sphere(const core_camera *c, int i, int j, const core_node *n,
                                  double *tc, double *b2)
{
    double o3[3], d[3];
    core_camera_ray(c, i + 0.5, j + 0.5, o3, d);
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
/* The start of every ray-caster test: a headless context and a renderer. No GL context
 * is a failure, saying why (a skip only with BLOBCAST_ALLOW_GL_SKIP=1, check.h); returns NULL, with
 * the failure counted, when the renderer cannot be created. */
static inline rc_renderer *rct_setup(glctx **ctx, int w, int h)
{
    char err[256];
    if (rct_context(ctx, w, h, err, sizeof err) != 0) {
        char why[400];
        snprintf(why, sizeof why, "no GL context can be made here: %s", err);
        test_gl_unavailable(why);
    }
    rc_renderer *r = NULL;
    int rc = rc_renderer_create(&r, err, sizeof err);
    CHECK(rc == 0, "rc_renderer_create: expected 0, got %d (%s)", rc, err);
    return rc ? NULL : r;
}
#endif

/* Renders with the GL ray caster and reads all buffers (xmalloc'd into the out pointers). */
static inline int rct_render_read(rc_renderer *r, const core_nodeset *s, const core_camera *c,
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
