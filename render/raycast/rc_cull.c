/* rc_cull.c: interior culling: nodes whose whole ball lies inside the surface draw no box.
 *
 * What is proven. Let g = sum_j h(K_j) with h(K) = K^2 - T K for the bounded field
 * (g = B (S^ - T) with B = sum K, so g > 0 implies B > 0 and S^ > T) and g = sum_j K_j - T
 * for the classic one. Node i is culled when g > 0 holds on the whole closed ball its box
 * fragments search: B(p_i, rho_i) for the bounded field, B(p_i, R_i) for the classic one
 * (the `ball` radii). Only the nodes of i's exact list have support reaching that ball; the
 * others are 0 there, so the list's sum is the field.
 *
 * The test: adaptive subdivision of the ball's cube into octants, a part that misses the
 * ball needs nothing, a part meeting it is proven by either of two lower bounds of g on the
 * part C (centre c, half-sides e_k), each exact arithmetic up to double rounding:
 * - Interval (zeroth order): per term, distance to p_j over C ranges over [dmin, dmax]
 *   (nearest point, farthest corner), so K_j over [K(dmax), K(dmin)]; h is convex with its
 *   minimum at K = T/2, so min_C h(K_j) is h at the clamped T/2. Sum of the minima.
 *   Loose when many terms each lose a little (a fluid: ~40-170 terms).
 * - Centred form (second order, Taylor with a one-sided Hessian bound): for x in C,
 *   g(x) = g(c) + grad g(c).(x-c) + int_0^1 (1-t) (x-c)^T H(c + t(x-c)) (x-c) dt, valid
 *   since every K_j is C^1 with a Lipschitz gradient (piecewise C^2, the kink of K'' at
 *   r = R_j is measure zero on a segment). g(c) and grad g(c) are computed exactly, so the
 *   linear term's minimum over C is -sum_k |d_k g(c)| e_k: the cancellation between terms
 *   that makes g flat inside a fluid is kept. The remainder needs only a lower bound m of
 *   v^T H v (|v| = 1) over C: g >= g(c) - sum_k |d_k g| e_k + min(m, 0) |e|^2 / 2. With
 *   u = r^2/R^2, q = 1 - u, y = x - p_j, K = s q^2 has Hessian -4s/R^2 (q I - 2 y y^T/R^2): its
 *   eigenvalues are -4sq/R^2 (twice) and -4s(1 - 3u)/R^2, both in
 *   [-4s(1 - u_min)/R^2, 4s(3 u_max - 1)/R^2] over the part's u range (0 where u >= 1).
 *   h(K_j)'s Hessian is 2 grad K grad K^T + (2K - T) Hess K; the first is positive
 *   semidefinite and dropped, the second is bounded below by the interval product of
 *   [2 Kmin - T, 2 Kmax - T] and the eigenvalue range. Classic: Hess K's range alone.
 *   Terms whose support misses the part (dmin >= R_j) are 0 on it and are dropped from the
 *   children's lists, so deep parts sum only the ~30-60 terms that reach them.
 * A part is split while neither bound is > 0, down to RC_CULL_DEPTH levels and within a
 * budget of RC_CULL_BUDGET bounded parts per node (children downhill of g first, so a
 * failing node fails soon); a part centre inside the ball where g(c) <= 0 is a real point
 * outside the surface and ends the node's test at once, as does g <= 0 at one of 14 probe
 * points on the sphere (checked first). A bound must exceed a margin of 1e-9 times the sum
 * of |h(K_j(c))| (far above double rounding).
 *
 * Sharing. The bounds are per term, so inside a fluid (~50 terms, field margin ~0.1 B)
 * they prove only parts of side ~0.08 R: thousands per ball from scratch. Neighbouring balls
 * overlap ~10-fold, so a part lying inside a ball already proven (g > 0 on all of it) is
 * proven too. The nodes are taken in 8 passes by the parity of a grid cell of side
 * max rho: the first pass proves from scratch, later ones mostly reuse the balls of earlier
 * passes (a node with proven neighbours on every side needs ~50 parts). Within a pass two
 * threads take halves and read only earlier passes' results. Cost bounds: a pool of
 * RC_CULL_MEAN_BUDGET parts per node for the whole test, and where a pass proves under 1
 * in RC_CULL_GIVE_UP of the balls that pass the probe (thin margins, e.g. a simulator frame
 * at T = 0.4) it stops, leaving those boxes drawn (after a first pass that proved under 1 in
 * 2 RC_CULL_GIVE_UP of its nodes, the whole test stops).

 * Why no pixel changes. A pixel's hit is the ray's first crossing t* > 0 of field - T from
 * < 0 to >= 0 (cpuref.h; with the eye inside the fluid, the first re-entry). The point
 * o + t* d is a surface point; the surface lies in the union of the balls and in no culled
 * ball (g > 0 on the whole closed ball: it holds no surface point), so it lies in a drawn
 * ball j. The ray has no crossing in (0, t*), so t* is the first crossing of j's segment:
 * if that segment starts inside, the ray must leave the surface between the segment's start
 * and t* (t* is a crossing into it), and j's search first leaves, then finds t*; every
 * other fragment reports a crossing >= t*. So the nearest fragment, its depth and its point
 * are those of the unculled image; the normal is evaluated at the same point from an exact
 * list, so it agrees up to the float rounding of a different summation order when two
 * boxes tie.
 *
 * Measured (2 cores): fluid lattice blocks (T 0.3): 50 % of 960, 74 % of 10k, 88 % of 100k
 * boxes culled, ~0.2 ms per node; dam-break frames (T 0.4): ~0.1-0.3 %, ~0.003-0.02 ms per node
 * (gives up). See docs/raycast.md. raycast.c caches the result with the lists (per scene
 * hash), so it is paid once per scene, not per frame.
 */
#include "rc_internal.h"

#include "field_spec.h"
#include "xalloc.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* Subdivision levels below the ball's cube (leaf side rho / 2^(depth - 1)) and the most
 * parts bounded per node. */
#define RC_CULL_DEPTH 5
#define RC_CULL_BUDGET 3000
/* ... and at most this many per node on average over the pass (bounds its cost: a scene
 * whose nodes fail slowly stops being tested, which only leaves boxes drawn). */
#define RC_CULL_MEAN_BUDGET 500
/* A pass gives up once fewer than 1 in this many of the balls it tried (past the probe, at
 * least 8) are proven; the test stops after a first pass that proved under 1 in twice this
 * many of its nodes. */
#define RC_CULL_GIVE_UP 2
/* Passes at least this large run on two threads. */
#define RC_CULL_PAR_MIN 256

/* min and max of finite doubles, inlined (libm's fmin/fmax are calls here). */
static inline double lo_of(double a, double b)
{
    return a < b ? a : b;
}

static inline double hi_of(double a, double b)
{
    return a > b ? a : b;
}

typedef struct cull_ctx {
    const double *terms; /* 8 per node: x, y, z, R^2, 1/R^2, s, 0, 0 */
    double T;
    int classic;
    double c[3], rad;
    long budget;
    uint32_t *scratch; /* (RC_CULL_DEPTH + 1) lists of up to stride terms */
    uint32_t stride;
    double *cover; /* 4 per ball already proven inside that meets this one: x, y, z, r^2 */
    uint32_t ncover;
} cull_ctx;

/* 1 when the box [lo, hi] lies in one of the balls already proven inside (g > 0 on it). */
static int part_covered(const cull_ctx *x, const double lo[3], const double hi[3])
{
    for (uint32_t m = 0; m < x->ncover; m++) {
        const double *b = x->cover + 4 * m;
        double d2 = 0.0;
        for (int k = 0; k < 3; k++) {
            double f = hi_of(fabs(b[k] - lo[k]), fabs(b[k] - hi[k]));
            d2 += f * f;
        }
        if (d2 <= b[3] * (1.0 - 1e-12))
            return 1;
    }
    return 0;
}

/* 1: g > 0 proven on the box [lo, hi] (where it meets the ball); 0: not proven within
 * the limits; -1: a point of the ball with g <= 0 was found. idx/cnt: the terms that may
 * reach the box. */
static int prove_part(cull_ctx *x, const uint32_t *idx, uint32_t cnt, const double lo[3],
                      const double hi[3], int depth)
{
    double d2 = 0.0, c[3], e[3];
    for (int k = 0; k < 3; k++) {
        double v = x->c[k] < lo[k] ? lo[k] - x->c[k] : (x->c[k] > hi[k] ? x->c[k] - hi[k] : 0.0);
        d2 += v * v;
        c[k] = 0.5 * (lo[k] + hi[k]);
        e[k] = 0.5 * (hi[k] - lo[k]);
    }
    if (d2 > x->rad * x->rad)
        return 1; /* misses the closed ball */
    if (part_covered(x, lo, hi))
        return 1;
    if (--x->budget < 0)
        return 0;
    const double T = x->T;
    uint32_t *kept = x->scratch + (size_t)depth * x->stride;
    uint32_t nk = 0;
    double g = x->classic ? -T : 0.0, gabs = T, gi = g, hlow = 0.0, grad[3] = {0.0, 0.0, 0.0};
    for (uint32_t m = 0; m < cnt; m++) {
        const double *b = x->terms + 8 * (size_t)idx[m]; /* x, y, z, R^2, 1/R^2, s */
        double dmin2 = 0.0, dmax2 = 0.0, rc2 = 0.0, dc[3];
        for (int k = 0; k < 3; k++) {
            double v = hi_of(hi_of(lo[k] - b[k], b[k] - hi[k]), 0.0);
            double f = fabs(b[k] - c[k]) + e[k];
            dmin2 += v * v;
            dmax2 += f * f;
            dc[k] = c[k] - b[k];
            rc2 += dc[k] * dc[k];
        }
        if (!(dmin2 < b[3]))
            continue; /* K_j = 0 on the whole box */
        kept[nk++] = idx[m];
        const double iR2 = b[4], s = b[5];
        double umin = dmin2 * iR2, umax = lo_of(dmax2 * iR2, 1.0), uc = rc2 * iR2;
        double kmax = fs_kernel(umin, s), kmin = fs_kernel(umax, s), kc = fs_kernel(uc, s);
        /* grad K at c = gk (c - p); eigenvalue range of Hess K over the box */
        double gk = 2.0 * fs_kernel_slope(uc, s) * iR2, lam_lo, lam_hi;
        fs_kernel_hessian_range(umin, umax, s, iR2, &lam_lo, &lam_hi);
        if (x->classic) {
            g += kc;
            gi += kmin;
            gabs += kc;
            for (int k = 0; k < 3; k++)
                grad[k] += gk * dc[k];
            hlow += lam_lo;
        } else {
            double hk = kc * (kc - T), dh = 2.0 * kc - T;
            g += hk;
            gabs += fabs(hk);
            double kk = lo_of(hi_of(T / 2, kmin), kmax);
            gi += kk * (kk - T);
            for (int k = 0; k < 3; k++)
                grad[k] += dh * gk * dc[k];
            double a = 2.0 * kmin - T, bb = 2.0 * kmax - T;
            /* the interval product [a, bb] x [lam_lo, lam_hi]: least corner */
            hlow += lo_of(lo_of(a * lam_lo, a * lam_hi), lo_of(bb * lam_lo, bb * lam_hi));
        }
    }
    double margin = 1e-9 * gabs;
    /* the centre is a point of the ball: g <= 0 there means the ball is not inside */
    double dcen2 = 0.0;
    for (int k = 0; k < 3; k++)
        dcen2 += (c[k] - x->c[k]) * (c[k] - x->c[k]);
    if (dcen2 <= x->rad * x->rad && g <= margin)
        return -1;
    double lin = 0.0, e2 = 0.0;
    for (int k = 0; k < 3; k++) {
        lin += fabs(grad[k]) * e[k];
        e2 += e[k] * e[k];
    }
    double gt = g - lin + 0.5 * lo_of(hlow, 0.0) * e2;
    if (gi > margin || gt > margin)
        return 1;
    if (depth == RC_CULL_DEPTH)
        return 0;
    /* children downhill of g first (those along -grad g): a failing node fails sooner */
    int first = (grad[0] < 0.0) | (grad[1] < 0.0) << 1 | (grad[2] < 0.0) << 2;
    static const int flips[8] = {0, 1, 2, 4, 3, 5, 6, 7};
    for (int t = 0; t < 8; t++) {
        int o = first ^ flips[t];
        double l[3], h[3];
        for (int k = 0; k < 3; k++) {
            l[k] = (o >> k) & 1 ? c[k] : lo[k];
            h[k] = (o >> k) & 1 ? hi[k] : c[k];
        }
        int r = prove_part(x, kept, nk, l, h, depth + 1);
        if (r <= 0)
            return r;
    }
    return 1;
}

/* g at the point y exactly (double), from the terms idx. */
static double g_at(const cull_ctx *x, const uint32_t *idx, uint32_t cnt, const double y[3])
{
    double g = x->classic ? -x->T : 0.0;
    for (uint32_t m = 0; m < cnt; m++) {
        const double *b = x->terms + 8 * (size_t)idx[m];
        double d0 = y[0] - b[0], d1 = y[1] - b[1], d2 = y[2] - b[2];
        double u = (d0 * d0 + d1 * d1 + d2 * d2) * b[4];
        if (u < 1.0)
            g += fs_excess_term(x->classic, fs_kernel(u, b[5]), x->T);
    }
    return g;
}

/* Necessary condition, cheap: g > 0 at 14 points of the ball's sphere (axes, diagonals).
 * Nodes at the surface usually fail it, before any subdivision. */
static int sphere_probe(const cull_ctx *x, const uint32_t *idx, uint32_t cnt)
{
    static const double q = 0.57735026918962576;
    static const double dir[14][3] = {
        {1, 0, 0},  {-1, 0, 0}, {0, 1, 0},   {0, -1, 0}, {0, 0, 1},   {0, 0, -1},  {q, q, q},
        {q, q, -q}, {q, -q, q}, {q, -q, -q}, {-q, q, q}, {-q, q, -q}, {-q, -q, q}, {-q, -q, -q}};
    for (int d = 0; d < 14; d++) {
        double y[3];
        for (int k = 0; k < 3; k++)
            y[k] = x->c[k] + x->rad * dir[d][k];
        if (!(g_at(x, idx, cnt, y) > 0.0))
            return 0;
    }
    return 1;
}

typedef struct cull_job {
    const rc_node *nodes;
    const double *terms;
    const float *ball;
    const rc_lists *exact;
    double T;
    int classic;
    uint8_t *inside;
    const uint8_t *colour; /* pass of each node; balls of earlier passes may cover parts */
    const uint32_t *order; /* the nodes of this job */
    uint32_t count, culled;
    int pass;
    long total; /* parts this job may bound; on return, what is left */
} cull_job;

static void *cull_nodes(void *arg)
{
    cull_job *j = arg;
    cull_ctx x;
    x.terms = j->terms;
    x.T = j->T;
    x.classic = j->classic;
    x.stride = j->exact->max_count ? j->exact->max_count : 1;
    x.scratch = xmalloc_array((size_t)(RC_CULL_DEPTH + 1) * x.stride, sizeof *x.scratch);
    x.cover = xmalloc_array((size_t)4 * x.stride, sizeof *x.cover);
    j->culled = 0;
    long total = j->total;
    uint64_t tried = 0;
    for (uint32_t o = 0; o < j->count && total > 0; o++) {
        uint32_t i = j->order[o];
        double b = j->ball[i];
        if (!(b > 0.0))
            continue;
        const uint32_t *idx = j->exact->index + j->exact->range[2 * i];
        uint32_t cnt = j->exact->range[2 * i + 1];
        x.c[0] = j->nodes[i].x;
        x.c[1] = j->nodes[i].y;
        x.c[2] = j->nodes[i].z;
        x.rad = b;
        x.budget = total < RC_CULL_BUDGET ? total : RC_CULL_BUDGET;
        /* balls of earlier passes proven inside that overlap this one (all in i's list:
         * |p_j - p_i| < b_i + b_j <= b_i + R_j); written before this pass began */
        x.ncover = 0;
        for (uint32_t m = 0; m < cnt; m++) {
            uint32_t k = idx[m];
            if (j->colour[k] >= j->pass || !j->inside[k])
                continue;
            double dx = j->nodes[k].x - x.c[0], dy = j->nodes[k].y - x.c[1],
                   dz = j->nodes[k].z - x.c[2], bk = j->ball[k];
            if (dx * dx + dy * dy + dz * dz >= (b + bk) * (b + bk))
                continue;
            double *w = x.cover + 4 * x.ncover++;
            w[0] = j->nodes[k].x;
            w[1] = j->nodes[k].y;
            w[2] = j->nodes[k].z;
            w[3] = bk * bk;
        }
        const double lo[3] = {x.c[0] - b, x.c[1] - b, x.c[2] - b},
                     hi[3] = {x.c[0] + b, x.c[1] + b, x.c[2] + b};
        long before = x.budget;
        if (!sphere_probe(&x, idx, cnt))
            continue;
        tried++;
        if (prove_part(&x, idx, cnt, lo, hi, 0) == 1) {
            j->inside[i] = 1;
            j->culled++;
        }
        total -= before - (x.budget > 0 ? x.budget : 0);
        /* when under 1 in RC_CULL_GIVE_UP of the balls that pass the probe are proven (a
         * thin margin of field - T), failures cost full budgets: give up this pass */
        if (tried >= 8 && (uint64_t)j->culled * RC_CULL_GIVE_UP < tried)
            total = 0;
    }
    j->total = total;
    free(x.scratch);
    free(x.cover);
    return NULL;
}

uint32_t rc_cull_interior(const rc_node *nodes, const float *ball, const rc_lists *exact,
                          float threshold, rc_field field, uint8_t *inside)
{
    uint32_t n = exact->nodes;
    if (n == 0)
        return 0;
    /* Passes: the parity (per axis) of a grid cell of side max ball, so that each pass's
     * nodes are spread out and later passes find most of their ball covered by proven
     * balls of earlier passes (speed only: every ball is proven either way). */
    double cell = 0.0, lo[3] = {nodes[0].x, nodes[0].y, nodes[0].z};
    for (uint32_t i = 0; i < n; i++) {
        cell = hi_of(cell, ball[i]);
        lo[0] = lo_of(lo[0], nodes[i].x);
        lo[1] = lo_of(lo[1], nodes[i].y);
        lo[2] = lo_of(lo[2], nodes[i].z);
    }
    double *terms = xmalloc_array((size_t)n * 8, sizeof *terms);
    for (uint32_t i = 0; i < n; i++) {
        double *t = terms + 8 * (size_t)i, r = nodes[i].r;
        t[0] = nodes[i].x;
        t[1] = nodes[i].y;
        t[2] = nodes[i].z;
        t[3] = r * r;
        t[4] = 1.0 / (r * r);
        t[5] = nodes[i].s;
        t[6] = t[7] = 0.0;
    }
    uint8_t *colour = xmalloc_array(n, 1);
    uint32_t *order = xmalloc_array(n, sizeof *order), start[9] = {0};
    for (uint32_t i = 0; i < n; i++) {
        inside[i] = 0;
        int c = 0;
        for (int k = 0; k < 3; k++) {
            double v = cell > 0.0 ? floor(((&nodes[i].x)[k] - lo[k]) / cell) : 0.0;
            c |= (fmod(v, 2.0) >= 1.0) << k;
        }
        colour[i] = (uint8_t)c;
        start[c + 1]++;
    }
    for (int c = 0; c < 8; c++)
        start[c + 1] += start[c];
    uint32_t fill[8];
    memcpy(fill, start, sizeof fill);
    for (uint32_t i = 0; i < n; i++)
        order[fill[colour[i]]++] = i;
    uint32_t culled = 0;
    long pool = (long)RC_CULL_MEAN_BUDGET * n; /* shared by the passes, in order */
    for (int c = 0; c < 8 && pool > 0; c++) {
        uint32_t m = start[c + 1] - start[c];
        cull_job jobs[2];
        for (int t = 0; t < 2; t++) {
            jobs[t] = (cull_job){nodes,
                                 terms,
                                 ball,
                                 exact,
                                 threshold,
                                 field == RC_FIELD_CLASSIC,
                                 inside,
                                 colour,
                                 order + start[c] + (t ? m / 2 : 0),
                                 t ? m - m / 2 : m / 2,
                                 0,
                                 c,
                                 pool / 2};
        }
        pthread_t th;
        /* two threads write disjoint inside[] entries and read only earlier passes' */
        if (m >= RC_CULL_PAR_MIN && pthread_create(&th, NULL, cull_nodes, &jobs[1]) == 0) {
            cull_nodes(&jobs[0]);
            pthread_join(th, NULL);
        } else {
            jobs[0].count = m;
            jobs[0].total = pool;
            cull_nodes(&jobs[0]);
            jobs[1].culled = 0;
            jobs[1].total = 0;
        }
        pool = jobs[0].total + jobs[1].total;
        culled += jobs[0].culled + jobs[1].culled;
        /* later passes are cheap only where earlier balls cover theirs: if the first pass
         * proved under 1 in 2 RC_CULL_GIVE_UP of its nodes, the rest would mostly fail at
         * full cost (a frame with a thin margin field - T), so stop */
        if (c == 0 && (uint64_t)culled * RC_CULL_GIVE_UP * 2 < m)
            break;
    }
    free(terms);
    free(colour);
    free(order);
    return culled;
}
