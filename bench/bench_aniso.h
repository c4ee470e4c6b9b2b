/* bench_aniso.h: kernel matrices for benchmark frames that carry none, until the viewer's
 * own anisotropy computation is there: a plain Yu & Turk 2010 estimate (docs/design.md
 * section 8's outline) from the frame's own neighbours. Per node, the neighbours within 2R
 * weighted 1 - (d / 2R)^3; their weighted covariance about the weighted mean; with fewer
 * than 25 neighbours the sphere; else its eigenvalues clamped to at least 1/4 of the
 * largest (k_r = 4) and the axes a_k proportional to them with a_0 a_1 a_2 = R^3 (the
 * sphere's volume). No centre smoothing. G = Q diag(1/a) Q^T. A cost model, not the
 * viewer's method: its surfaces are what such kernels give, and its matrices' condition
 * numbers (<= 4) are those of the method. */
#ifndef BLOBCAST_BENCH_ANISO_H
#define BLOBCAST_BENCH_ANISO_H

#include "field.h"
#include "nodeset.h"
#include "xalloc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct bench_aniso_acc {
    const core_nodeset *s;
    double p[3], r;
    double w, m[3], c[6];
    int n;
} bench_aniso_acc;

static int bench_aniso_visit(uint32_t j, void *ctx)
{
    bench_aniso_acc *a = ctx;
    const core_node *q = &a->s->nodes[j];
    double d[3] = {q->x - a->p[0], q->y - a->p[1], q->z - a->p[2]};
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / a->r;
    if (!(l < 1.0))
        return 0;
    double w = 1.0 - l * l * l;
    a->w += w;
    a->n++;
    for (int k = 0; k < 3; k++)
        a->m[k] += w * d[k];
    a->c[0] += w * d[0] * d[0], a->c[1] += w * d[0] * d[1], a->c[2] += w * d[0] * d[2];
    a->c[3] += w * d[1] * d[1], a->c[4] += w * d[1] * d[2], a->c[5] += w * d[2] * d[2];
    return 0;
}

/* Cyclic Jacobi on the symmetric a (3x3, row-major): eigenvalues in e, eigenvectors in the
 * columns of v. */
static void bench_aniso_jacobi(double a[3][3], double e[3], double v[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            v[i][j] = i == j;
    for (int sweep = 0; sweep < 30; sweep++) {
        double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        if (!(off > 1e-30 * (a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2])))
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (a[p][q] == 0.0)
                    continue;
                double th = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                double t = (th >= 0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 3; k++) {
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
    }
    for (int k = 0; k < 3; k++)
        e[k] = a[k][k];
}

/* Gives s (nodes loaded, no matrices) the estimate's matrices and recomputes its bounds. */
static void bench_aniso_attach(core_nodeset *s)
{
    float *g = xmalloc_array(s->count ? s->count : 1, 6 * sizeof *g);
    core_node *tmp = xmalloc_array(s->count ? s->count : 1, sizeof *tmp);
    for (uint32_t i = 0; i < s->count; i++) {
        tmp[i] = s->nodes[i];
        tmp[i].r *= 2.0f; /* the grid's reach: the anisotropy radius 2R */
    }
    core_grid *grid = core_grid_create(tmp, s->count, 0.0);
    for (uint32_t i = 0; i < s->count; i++) {
        const core_node *n = &s->nodes[i];
        bench_aniso_acc a = {.s = s, .p = {n->x, n->y, n->z}, .r = 2.0 * n->r};
        core_grid_visit_box(grid, a.p, a.p, bench_aniso_visit, &a);
        float *gi = g + 6 * (size_t)i;
        double R = n->r;
        if (a.n < 25 || !(a.w > 0.0)) {
            float d = (float)(1.0 / R);
            const float sph[6] = {d, 0, 0, d, 0, d};
            memcpy(gi, sph, sizeof sph);
            continue;
        }
        double m[3] = {a.m[0] / a.w, a.m[1] / a.w, a.m[2] / a.w};
        double c[3][3] = {
            {a.c[0] / a.w - m[0] * m[0], a.c[1] / a.w - m[0] * m[1], a.c[2] / a.w - m[0] * m[2]},
            {0, a.c[3] / a.w - m[1] * m[1], a.c[4] / a.w - m[1] * m[2]},
            {0, 0, a.c[5] / a.w - m[2] * m[2]}};
        c[1][0] = c[0][1], c[2][0] = c[0][2], c[2][1] = c[1][2];
        double e[3], v[3][3];
        bench_aniso_jacobi(c, e, v);
        double emax = fmax(e[0], fmax(e[1], e[2]));
        for (int k = 0; k < 3; k++)
            e[k] = fmax(e[k], emax / 4.0);
        double scale = R / cbrt(e[0] * e[1] * e[2]), ax[3];
        for (int k = 0; k < 3; k++)
            ax[k] = scale * e[k];
        double gm[3][3];
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++) {
                gm[p][q] = 0.0;
                for (int k = 0; k < 3; k++)
                    gm[p][q] += v[p][k] * v[q][k] / ax[k];
            }
        gi[0] = (float)gm[0][0], gi[1] = (float)gm[0][1], gi[2] = (float)gm[0][2];
        gi[3] = (float)gm[1][1], gi[4] = (float)gm[1][2], gi[5] = (float)gm[2][2];
    }
    core_grid_destroy(grid);
    free(tmp);
    s->aniso = xrealloc_array(s->aniso, s->capacity ? s->capacity : 1, 6 * sizeof *s->aniso);
    memcpy(s->aniso, g, (size_t)s->count * 6 * sizeof *g);
    s->has_aniso = 1;
    core_nodeset_update_bounds(s);
    free(g);
}

#endif
