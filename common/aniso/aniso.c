/* aniso.c: the anisotropic kernels of aniso.h.
 *
 * The cost is the neighbour sums: at r = 1.5 R = 3 spacings an interior node has ~110
 * neighbours. The grid's cell is r/2, so node i's candidates are 5 x 5 runs of 5 cells, each
 * run contiguous in the sorted (cell-major, x fastest) copy of the positions, and the inner
 * loop is branch-free over those runs: ~400 candidates per node, about 3.5x the ball, read
 * in order. The sums are taken relative to x_i in float (the offsets are ~r, so float holds
 * them to 1e-7 r); the covariance and its eigen-decomposition are double.
 *
 * Determinism: each node's sums visit its candidates in the same order whatever the thread
 * split (cell order, then position in the cell, which the counting sort keeps stable), so the
 * output does not depend on params->threads.
 */
#include "aniso.h"

#include "bc_clock.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The neighbour sums use SSE2 where there is SSE2 (every x86-64), plain C elsewhere. */
#if defined(__SSE2__)
#define ANISO_SSE 1
#include <emmintrin.h>
#else
#define ANISO_SSE 0
#endif

void aniso_params_default(aniso_params *p)
{
    *p = (aniso_params){
        .radius = 1.5f,
        .scale = 1.0f,
        .power = 2.0f,
        .ratio = 8.0f,
        .volume = 1,
        .min_neighbours = 25,
        .sparse = 1.0f,
        .lambda = 0.0f,
        .threads = 2,
    };
}

int aniso_params_check(const aniso_params *p)
{
    if (!(p->radius >= 0.5f && p->radius <= 4.0f) || !(p->scale > 0.1f && p->scale <= 4.0f) ||
        !(p->power >= 0.0f && p->power <= 4.0f) ||
        !(p->ratio >= 1.0f && p->ratio <= ANISO_RATIO_MAX) || (p->volume != 0 && p->volume != 1) ||
        p->min_neighbours < 0 || p->min_neighbours > 1000 ||
        !(p->sparse > 0.1f && p->sparse <= 4.0f) || !(p->lambda >= 0.0f && p->lambda <= 1.0f) ||
        p->threads < 1 || p->threads > 64)
        return -EINVAL;
    return 0;
}

int aniso_params_parse(aniso_params *p, const char *spec, char *bad, size_t badlen)
{
    aniso_params q = *p;
    const char *s = spec;
    while (*s) {
        size_t n = strcspn(s, ",");
        char item[64];
        if (n == 0 || n >= sizeof item) {
            snprintf(bad, badlen, "%.*s", (int)n, s);
            return -EINVAL;
        }
        memcpy(item, s, n);
        item[n] = 0;
        char *eq = strchr(item, '=');
        char *end = NULL;
        double v = eq ? strtod(eq + 1, &end) : 0.0;
        if (!eq || end == eq + 1 || *end || !isfinite(v)) {
            snprintf(bad, badlen, "%s", item);
            return -EINVAL;
        }
        *eq = 0;
        if (!strcmp(item, "radius"))
            q.radius = (float)v;
        else if (!strcmp(item, "scale"))
            q.scale = (float)v;
        else if (!strcmp(item, "power"))
            q.power = (float)v;
        else if (!strcmp(item, "ratio"))
            q.ratio = (float)v;
        else if (!strcmp(item, "volume") && (v == 0 || v == 1))
            q.volume = (int)v;
        else if (!strcmp(item, "neighbours") && v == floor(v) && fabs(v) < 1e6)
            q.min_neighbours = (int)v;
        else if (!strcmp(item, "sparse"))
            q.sparse = (float)v;
        else if (!strcmp(item, "lambda"))
            q.lambda = (float)v;
        else if (!strcmp(item, "threads") && v == floor(v) && fabs(v) < 1e6)
            q.threads = (int)v;
        else {
            *eq = '=';
            snprintf(bad, badlen, "%s", item);
            return -EINVAL;
        }
        s += n;
        if (*s == ',')
            s++;
    }
    if (aniso_params_check(&q)) {
        snprintf(bad, badlen, "%s (a value out of range)", spec);
        return -EINVAL;
    }
    *p = q;
    return 0;
}

/* ---- one node's kernel from its sums ---- */

/* The weighted sums over a node's neighbourhood, offsets d = x_j - x_i. */
typedef struct nb_sums {
    float w, d[3], dd[6]; /* dd: xx xy xz yy yz zz */
    float count;          /* points within r, self included */
} nb_sums;

/* Cyclic Jacobi on a symmetric 3x3 a (overwritten): eigenvalues in e, eigenvectors as the
 * columns of v. Returns 0, or -1 when it did not converge. */
static int jacobi3(double a[3][3], double e[3], double v[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            v[i][j] = i == j;
    for (int i = 0; i < 3; i++)
        e[i] = a[i][i];
    for (int sweep = 0; sweep < 32; sweep++) {
        double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
        double diag = fabs(a[0][0]) + fabs(a[1][1]) + fabs(a[2][2]);
        if (off <= 1e-12 * diag || off == 0.0) { /* far below float's 6e-8 */
            for (int i = 0; i < 3; i++)
                e[i] = a[i][i];
            return 0;
        }
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (a[p][q] == 0.0)
                    continue;
                double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 3; k++) { /* a = J^T a J */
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
    return -1;
}

enum node_kind { NODE_ANISO = 0, NODE_SPARSE = 1, NODE_DEGENERATE = 2 };

static double axis_factor(double ratio_sigma, const aniso_params *p)
{
    double f = p->power == 1.0f   ? ratio_sigma
               : p->power == 2.0f ? ratio_sigma * ratio_sigma
                                  : pow(ratio_sigma, (double)p->power);
    double lo = 1.0 / (double)p->ratio;
    return f > lo ? f : lo;
}

/* Node i's G (6 floats) and centre shift m (3 floats, the offset of the weighted mean). */
static int node_kernel(const aniso_params *p, float R, const nb_sums *s, float g[6], float m_out[3])
{
    m_out[0] = m_out[1] = m_out[2] = 0.0f;
    if (s->count - 1.0f < (float)p->min_neighbours) {
        aniso_isotropic(g, p->sparse * R);
        return NODE_SPARSE;
    }
    double W = s->w, m[3], c[3][3];
    for (int k = 0; k < 3; k++)
        m[k] = s->d[k] / W;
    static const int ij[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
    for (int k = 0; k < 6; k++) {
        int a = ij[k][0], b = ij[k][1];
        c[a][b] = c[b][a] = s->dd[k] / W - m[a] * m[b];
    }
    double e[3], v[3][3];
    int rc = jacobi3(c, e, v);
    int o[3] = {0, 1, 2}; /* eigenvalues in descending order */
    for (int a = 0; a < 2; a++)
        for (int b = a + 1; b < 3; b++)
            if (e[o[b]] > e[o[a]]) {
                int t = o[a];
                o[a] = o[b];
                o[b] = t;
            }
    double e1 = e[o[0]], e3 = e[o[2]];
    /* Rank < 3 to precision (coincident, collinear or coplanar points), a solve that did not
     * converge, or a sum that overflowed: the isotropic kernel. */
    if (rc || !isfinite(e1) || !isfinite(e3) || !(e1 > 1e-12 * (double)R * R) ||
        !(e3 > 1e-5 * e1)) {
        aniso_isotropic(g, R);
        return NODE_DEGENERATE;
    }
    double f[3];
    for (int k = 0; k < 3; k++)
        f[k] = axis_factor(e[o[k]] / e1, p);
    if (p->volume) {
        double norm = cbrt(f[0] * f[1] * f[2]);
        for (int k = 0; k < 3; k++)
            f[k] /= norm;
    }
    double inv[3];
    for (int k = 0; k < 3; k++)
        inv[k] = 1.0 / ((double)R * p->scale * f[k]);
    for (int k = 0; k < 6; k++) {
        int a = ij[k][0], b = ij[k][1];
        double sum = 0.0;
        for (int t = 0; t < 3; t++)
            sum += inv[t] * v[a][o[t]] * v[b][o[t]];
        g[k] = (float)sum;
    }
    for (int k = 0; k < 3; k++)
        m_out[k] = (float)(m[k] * p->lambda);
    return NODE_ANISO;
}

/* ---- the grid ---- */

enum { LANES = 4 }; /* the neighbour sums' block: one SSE register per partial sum */

typedef struct grid {
    float cell, lo[3];
    int dim[3], reach;
    uint32_t *cell_start; /* ncells + 1 */
    uint32_t *order;      /* sorted position -> node */
    uint32_t *node_cell;  /* sorted position -> cell */
    float *sx, *sy, *sz;  /* sorted positions */
} grid;

static void grid_build(grid *gr, const float *pos, size_t stride, uint32_t n, float r)
{
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < n; i++) /* NaN compares false: left out */
        for (int a = 0; a < 3; a++) {
            float x = pos[i * stride + a];
            lo[a] = x < lo[a] ? x : lo[a];
            hi[a] = x > hi[a] ? x : hi[a];
        }
    /* Cells of r/2, unless the extent would need more than ~4 cells per node (a stray node
     * far away): then larger cells, and the reach grows to keep covering r. */
    double cell = 0.5 * r, cells;
    for (;;) {
        cells = 1.0;
        for (int a = 0; a < 3; a++)
            cells *= floor((double)(hi[a] - lo[a]) / cell) + 1.0;
        if (cells <= 4.0 * n + 64.0)
            break;
        cell *= 1.25 * cbrt(cells / (4.0 * n + 64.0));
    }
    for (int a = 0; a < 3; a++)
        if (!(lo[a] <= hi[a]))
            lo[a] = hi[a] = 0.0f; /* every position NaN */
    gr->cell = (float)cell;
    gr->reach = (int)ceil((double)r / cell);
    for (int a = 0; a < 3; a++) {
        gr->lo[a] = lo[a];
        gr->dim[a] = (int)(floor((double)(hi[a] - lo[a]) / cell) + 1.0);
    }
    size_t nc = (size_t)gr->dim[0] * gr->dim[1] * gr->dim[2];
    gr->cell_start = xcalloc(nc + 1, sizeof *gr->cell_start);
    gr->order = xmalloc_array(n, sizeof *gr->order);
    gr->node_cell = xmalloc_array(n, sizeof *gr->node_cell);
    uint32_t *cell_of = xmalloc_array(n, sizeof *cell_of);
    for (uint32_t i = 0; i < n; i++) {
        int c[3];
        for (int a = 0; a < 3; a++) { /* a NaN (which the caller's checks then refuse) bins at 0 */
            double u = ((double)pos[i * stride + a] - lo[a]) / cell;
            c[a] = u >= 0.0 ? (u < gr->dim[a] ? (int)u : gr->dim[a] - 1) : 0;
        }
        cell_of[i] = (uint32_t)(((size_t)c[2] * gr->dim[1] + c[1]) * gr->dim[0] + c[0]);
        gr->cell_start[cell_of[i] + 1]++;
    }
    for (size_t c = 0; c < nc; c++)
        gr->cell_start[c + 1] += gr->cell_start[c];
    uint32_t *fill = xmalloc_array(nc, sizeof *fill);
    memcpy(fill, gr->cell_start, nc * sizeof *fill);
    gr->sx = xcalloc((size_t)n + LANES, sizeof(float));
    gr->sy = xcalloc((size_t)n + LANES, sizeof(float));
    gr->sz = xcalloc((size_t)n + LANES, sizeof(float));
    for (uint32_t i = 0; i < n; i++) { /* stable: a cell keeps its nodes in index order */
        uint32_t k = fill[cell_of[i]]++;
        gr->order[k] = i;
        gr->node_cell[k] = cell_of[i];
        gr->sx[k] = pos[i * stride + 0];
        gr->sy[k] = pos[i * stride + 1];
        gr->sz[k] = pos[i * stride + 2];
    }
    free(fill);
    free(cell_of);
}

static void grid_free(grid *gr)
{
    free(gr->cell_start), free(gr->order), free(gr->node_cell);
    free(gr->sx), free(gr->sy), free(gr->sz);
}

/* ---- the work, split over threads ---- */

typedef struct job {
    const aniso_params *p;
    const float *pos;
    size_t stride;
    uint32_t n;
    float R, r;
    const uint32_t *start, *idx; /* lists, or NULL: the grid */
    const grid *gr;
    float *G, *centres;
    uint32_t first, last; /* this thread's share (sorted positions, or nodes for lists) */
    uint32_t sparse, degenerate;
    double neighbours;
} job;

static void finish_node(job *jb, uint32_t i, const nb_sums *s)
{
    float m[3];
    int kind = node_kernel(jb->p, jb->R, s, jb->G + 6 * (size_t)i, m);
    jb->sparse += kind == NODE_SPARSE;
    jb->degenerate += kind == NODE_DEGENERATE;
    jb->neighbours += s->count - 1.0f;
    if (jb->centres)
        for (int a = 0; a < 3; a++)
            jb->centres[3 * (size_t)i + a] = jb->pos[i * jb->stride + a] + m[a];
}

static void run_grid(job *jb)
{
    const grid *gr = jb->gr;
    const float r2 = jb->r * jb->r, inv_r3 = 1.0f / (jb->r * jb->r * jb->r);
    const int reach = gr->reach, dx0 = gr->dim[0], dy0 = gr->dim[1], dz0 = gr->dim[2];
    for (uint32_t k = jb->first; k < jb->last; k++) {
        if (gr->order[k] >= jb->n)
            continue; /* a neighbour-only point */
        uint32_t c = gr->node_cell[k];
        int cx = (int)(c % (uint32_t)dx0), cy = (int)(c / (uint32_t)dx0 % (uint32_t)dy0),
            cz = (int)(c / ((uint32_t)dx0 * (uint32_t)dy0));
        float xi = gr->sx[k], yi = gr->sy[k], zi = gr->sz[k];
        /* LANES partial sums per quantity, one SSE register each: a run's last block is
         * masked by index (the sorted arrays are padded by LANES), so each lane's sum is in
         * a fixed order and the result does not depend on how the work is split */
        float t[11];
        int x0 = cx - reach < 0 ? 0 : cx - reach, x1 = cx + reach >= dx0 ? dx0 - 1 : cx + reach;
        const float *sx = gr->sx, *sy = gr->sy, *sz = gr->sz;
#if ANISO_SSE
        __m128 acc[11];
        for (int q = 0; q < 11; q++)
            acc[q] = _mm_setzero_ps();
        const __m128 vx = _mm_set1_ps(xi), vy = _mm_set1_ps(yi), vz = _mm_set1_ps(zi);
        const __m128 vr2 = _mm_set1_ps(r2), vinv = _mm_set1_ps(inv_r3), one = _mm_set1_ps(1.0f);
        const __m128i lane = _mm_set_epi32(3, 2, 1, 0);
#else
        float acc[11] = {0};
#endif
        for (int z = cz - reach; z <= cz + reach; z++) {
            if (z < 0 || z >= dz0)
                continue;
            for (int y = cy - reach; y <= cy + reach; y++) {
                if (y < 0 || y >= dy0)
                    continue;
                size_t row = ((size_t)z * dy0 + y) * dx0;
                uint32_t lo = gr->cell_start[row + x0], hi = gr->cell_start[row + x1 + 1];
#if ANISO_SSE
                const __m128i vhi = _mm_set1_epi32((int)hi);
                for (uint32_t j = lo; j < hi; j += LANES) {
                    __m128 ex = _mm_sub_ps(_mm_loadu_ps(sx + j), vx);
                    __m128 ey = _mm_sub_ps(_mm_loadu_ps(sy + j), vy);
                    __m128 ez = _mm_sub_ps(_mm_loadu_ps(sz + j), vz);
                    __m128 d2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ex, ex), _mm_mul_ps(ey, ey)),
                                           _mm_mul_ps(ez, ez));
                    __m128i idx = _mm_add_epi32(_mm_set1_epi32((int)j), lane);
                    __m128 ok = _mm_and_ps(_mm_castsi128_ps(_mm_cmplt_epi32(idx, vhi)),
                                           _mm_cmplt_ps(d2, vr2));
                    __m128 wj = _mm_sub_ps(one, _mm_mul_ps(_mm_mul_ps(d2, _mm_sqrt_ps(d2)), vinv));
                    wj = _mm_and_ps(ok, wj);
                    __m128 wx = _mm_mul_ps(wj, ex), wy = _mm_mul_ps(wj, ey),
                           wz = _mm_mul_ps(wj, ez);
                    acc[0] = _mm_add_ps(acc[0], wj);
                    acc[1] = _mm_add_ps(acc[1], _mm_and_ps(ok, one));
                    acc[2] = _mm_add_ps(acc[2], wx);
                    acc[3] = _mm_add_ps(acc[3], wy);
                    acc[4] = _mm_add_ps(acc[4], wz);
                    acc[5] = _mm_add_ps(acc[5], _mm_mul_ps(wx, ex));
                    acc[6] = _mm_add_ps(acc[6], _mm_mul_ps(wx, ey));
                    acc[7] = _mm_add_ps(acc[7], _mm_mul_ps(wx, ez));
                    acc[8] = _mm_add_ps(acc[8], _mm_mul_ps(wy, ey));
                    acc[9] = _mm_add_ps(acc[9], _mm_mul_ps(wy, ez));
                    acc[10] = _mm_add_ps(acc[10], _mm_mul_ps(wz, ez));
                }
#else
                for (uint32_t j = lo; j < hi; j++) {
                    float ex = sx[j] - xi, ey = sy[j] - yi, ez = sz[j] - zi;
                    float d2 = ex * ex + ey * ey + ez * ez;
                    if (!(d2 < r2))
                        continue;
                    float wj = 1.0f - d2 * sqrtf(d2) * inv_r3;
                    acc[0] += wj, acc[1] += 1.0f;
                    acc[2] += wj * ex, acc[3] += wj * ey, acc[4] += wj * ez;
                    acc[5] += wj * ex * ex, acc[6] += wj * ex * ey, acc[7] += wj * ex * ez;
                    acc[8] += wj * ey * ey, acc[9] += wj * ey * ez, acc[10] += wj * ez * ez;
                }
#endif
            }
        }
#if ANISO_SSE
        for (int q = 0; q < 11; q++) {
            float l4[4];
            _mm_storeu_ps(l4, acc[q]);
            t[q] = (l4[0] + l4[1]) + (l4[2] + l4[3]);
        }
#else
        memcpy(t, acc, sizeof t);
#endif
        float w = t[0], cnt = t[1], s0 = t[2], s1 = t[3], s2 = t[4], q0 = t[5], q1 = t[6],
              q2 = t[7], q3 = t[8], q4 = t[9], q5 = t[10];
        nb_sums s = {w, {s0, s1, s2}, {q0, q1, q2, q3, q4, q5}, cnt};
        finish_node(jb, gr->order[k], &s);
    }
}

static void run_lists(job *jb)
{
    const float r2 = jb->r * jb->r, inv_r3 = 1.0f / (jb->r * jb->r * jb->r);
    for (uint32_t i = jb->first; i < jb->last; i++) {
        const float *xi = jb->pos + i * jb->stride;
        nb_sums s = {1.0f, {0}, {0}, 1.0f}; /* self: weight 1, offset 0 */
        for (uint32_t k = jb->start[i]; k < jb->start[i + 1]; k++) {
            const float *xj = jb->pos + (size_t)jb->idx[k] * jb->stride;
            float e[3] = {xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]};
            float d2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
            if (!(d2 < r2))
                continue;
            float wj = 1.0f - d2 * sqrtf(d2) * inv_r3;
            s.w += wj;
            s.count += 1.0f;
            for (int a = 0; a < 3; a++)
                s.d[a] += wj * e[a];
            s.dd[0] += wj * e[0] * e[0], s.dd[1] += wj * e[0] * e[1], s.dd[2] += wj * e[0] * e[2];
            s.dd[3] += wj * e[1] * e[1], s.dd[4] += wj * e[1] * e[2], s.dd[5] += wj * e[2] * e[2];
        }
        finish_node(jb, i, &s);
    }
}

static void *job_main(void *arg)
{
    job *jb = arg;
    if (jb->start)
        run_lists(jb);
    else
        run_grid(jb);
    return NULL;
}

int aniso_compute(const aniso_params *p, const float *pos, size_t stride, uint32_t n,
                  uint32_t n_all, float R, const uint32_t *start, const uint32_t *idx,
                  float list_radius, float *G, float *centres, aniso_stats *stats)
{
    if (aniso_params_check(p) || !(R > 0.0f) || !isfinite(R) || n_all > (1u << 31) || n_all < n ||
        stride < 3)
        return -EINVAL;
    double t0 = bc_clock_s(CLOCK_MONOTONIC);
    float r = p->radius * R;
    int use_lists = start && idx && list_radius >= r;
    grid gr = {0};
    if (!use_lists && n)
        grid_build(&gr, pos, stride, n_all, r);
    int nt = p->threads;
    uint32_t span = use_lists ? n : n ? n_all : 0; /* what the threads split */
    if ((uint32_t)nt > span / 256 + 1)
        nt = (int)(span / 256 + 1); /* small sets: a thread's start costs more than its share */
    job jobs[64];
    pthread_t tid[64];
    for (int t = 0; t < nt; t++) {
        jobs[t] = (job){.p = p,
                        .pos = pos,
                        .stride = stride,
                        .n = n,
                        .R = R,
                        .r = r,
                        .start = use_lists ? start : NULL,
                        .idx = use_lists ? idx : NULL,
                        .gr = &gr,
                        .G = G,
                        .centres = centres,
                        .first = (uint32_t)((uint64_t)span * t / nt),
                        .last = (uint32_t)((uint64_t)span * (t + 1) / nt)};
    }
    int started = 0;
    for (int t = 1; t < nt; t++) {
        if (pthread_create(&tid[t], NULL, job_main, &jobs[t]) != 0)
            break; /* the caller does the rest */
        started = t;
    }
    job_main(&jobs[0]);
    for (int t = started + 1; t < nt; t++)
        job_main(&jobs[t]);
    for (int t = 1; t <= started; t++)
        pthread_join(tid[t], NULL);
    aniso_stats st = {.nodes = n};
    double nbsum = 0.0;
    for (int t = 0; t < nt; t++) {
        st.sparse += jobs[t].sparse;
        st.degenerate += jobs[t].degenerate;
        nbsum += jobs[t].neighbours;
    }
    st.mean_neighbours = n ? nbsum / n : 0.0;
    if (!use_lists && n)
        grid_free(&gr);
    st.seconds = bc_clock_s(CLOCK_MONOTONIC) - t0;
    if (stats)
        *stats = st;
    return 0;
}
