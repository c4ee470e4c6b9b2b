/* aniso_test_util.h: anisotropic kernels for tests: G = Q diag(1/a) Q^T from semi-axes a and
 * a rotation Q (random, from the test's own seed), and a scene given one matrix per node.
 * The matrices are rounded to float as a frame stores them; tests that need the exact
 * ellipsoid use the float matrix through field_spec.h or their own double arithmetic on it. */
#ifndef BLOBCAST_TESTS_ANISO_TEST_UTIL_H
#define BLOBCAST_TESTS_ANISO_TEST_UTIL_H

#include "check.h"
#include "nodeset.h"

#include "xalloc.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

/* A uniformly random rotation (unit quaternion from three uniforms, Shoemake), row-major. */
static inline void aniso_random_rotation(uint64_t *rng, double q[9])
{
    double u1 = check_urand(rng), u2 = 2.0 * M_PI * check_urand(rng),
           u3 = 2.0 * M_PI * check_urand(rng);
    double a = sqrt(1.0 - u1), b = sqrt(u1);
    double w = a * sin(u2), x = a * cos(u2), y = b * sin(u3), z = b * cos(u3);
    double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                   2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                   2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
    for (int k = 0; k < 9; k++)
        q[k] = m[k];
}

/* g = Q diag(1/a0, 1/a1, 1/a2) Q^T (columns of Q are the axes), in field_spec.h's layout. */
static inline void aniso_matrix(const double q[9], const double a[3], float g[6])
{
    double m[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            m[i][j] = 0.0;
            for (int k = 0; k < 3; k++)
                m[i][j] += q[3 * i + k] * q[3 * j + k] / a[k];
        }
    g[0] = (float)m[0][0];
    g[1] = (float)m[0][1];
    g[2] = (float)m[0][2];
    g[3] = (float)m[1][1];
    g[4] = (float)m[1][2];
    g[5] = (float)m[2][2];
}

/* Gives s (its nodes already added) the matrices g (6 per node) and recomputes its bounds. */
static inline void aniso_scene_attach(core_nodeset *s, const float *g)
{
    s->aniso = xrealloc_array(s->aniso, s->capacity ? s->capacity : 1, 6 * sizeof *s->aniso);
    for (size_t k = 0; k < 6 * (size_t)s->count; k++)
        s->aniso[k] = g[k];
    s->has_aniso = 1;
    core_nodeset_update_bounds(s);
}

/* Node i's matrix: a needle or pancake of condition number kappa (axes R sqrt-scaled so the
 * volume is the sphere's, as Yu & Turk's kernels keep it) about a random rotation; kind 0
 * needle (one long axis), 1 pancake (one short axis), 2 three unequal axes. */
static inline void aniso_random_matrix(uint64_t *rng, double R, double kappa, int kind, float g[6])
{
    double q[9], a[3];
    aniso_random_rotation(rng, q);
    if (kind == 0) {
        double c = R / cbrt(kappa); /* a = (c kappa, c, c), a0 a1 a2 = R^3 */
        a[0] = c * kappa;
        a[1] = a[2] = c;
    } else if (kind == 1) {
        /* two long axes L and one short L / kappa with L^2 (L / kappa) = R^3 */
        double L = R * cbrt(kappa);
        a[0] = a[1] = L;
        a[2] = L / kappa;
    } else {
        double L = R * cbrt(kappa); /* L, L / sqrt(kappa), L / kappa: product R^3 / sqrt(kappa) */
        a[0] = L;
        a[1] = L / sqrt(kappa);
        a[2] = L / kappa;
    }
    aniso_matrix(q, a, g);
}

/* Every node of s gets a random kernel (aniso_random_matrix, shape by index) of condition
 * number uniform in [1, kappa], from *rng. */
static inline void aniso_give_kernels(uint64_t *rng, core_nodeset *s, double kappa)
{
    float *g = xmalloc_array(s->count ? s->count : 1, 6 * sizeof *g);
    for (uint32_t i = 0; i < s->count; i++)
        aniso_random_matrix(rng, s->nodes[i].r, 1.0 + (kappa - 1.0) * check_urand(rng), i % 3,
                            g + 6 * i);
    aniso_scene_attach(s, g);
    free(g);
}

#endif
