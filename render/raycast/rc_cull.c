/* rc_cull.c: interior culling: nodes whose whole ball lies inside the surface draw no box.
 *
 * What is proven. Let g = sum_j h(K_j) with h(K) = K^2 - T K for the bounded field
 * (g = B (S^ - T) with B = sum K, so g > 0 implies B > 0 and S^ > T: strengths are > 0) and
 * g = sum_j K_j - T for the classic one. Node i is culled when g > 0 holds on the whole closed
 * ball its box fragments search: B(p_i, rho_i) for the bounded field, B(p_i, R_i) for the
 * classic one (the `ball` radii).
 *
 * Shared cells. Inside a fluid the margin is thin (the bounded field ~0.47 against T = 0.4 on
 * the dam-break frames: g ~ 0.4 against terms of up to ~0.6 each, ~130 of them) and g is
 * bumpy at the scale of the particle spacing, so a proof needs cells of ~0.05 R. Balls
 * overlap ~10-fold, so the cells are not the ball's but one uniform grid over the scene, of
 * side a = RC_CULL_CELL x the least R, each proven at most once (a byte per cell: unknown,
 * proven, failed) and shared by every ball that meets it. Ball i is culled when every cell
 * meeting the closed ball is proven. A cell is proven by any of three lower bounds of g on
 * it, and failing all three, by its 8 octants, down to RC_CULL_DEPTH levels; terms whose
 * support misses a part are left out of its octants' lists.
 * - Interval (zeroth order): per term, the distance to p_j over the part ranges over
 *   [dmin, dmax], so K_j over [K(dmax), K(dmin)]; h is convex with its minimum at K = T/2, so
 *   min h(K_j) is h at the clamped T/2. Sum of the minima. Wins near a single dominant term.
 * - Centred form (second order, per-term Hessian): g(c) and grad g(c) exact, and a lower
 *   bound m of v^T H v from per-term eigenvalue ranges of Hess K (field_spec.h):
 *   g >= g(c) - sum_k |d_k g(c)| e_k + min(m, 0) |e|^2 / 2. h(K_j)'s Hessian is
 *   2 grad K grad K^T (dropped, >= 0) + (2K - T) Hess K (interval product).
 * - Third order, exact Hessian: each term's polynomial P_j (K_j's formula, (1 - u)^2, extended
 *   past its support, u > 1) bounds its field from below on the part: for the bounded field
 *   P = K (K - T) <= 0 = field where s (u - 1)^2 <= T, so P_j <= h(K_j) on the part while its
 *   largest u is <= 1 + sqrt(T / s) (else this bound is not used on the part); for the
 *   classic field a term whose support the part crosses is left out (its field is >= 0).
 *   Q = sum P_j is a polynomial, so Q(c + d) = Q + grad Q.d + d^T H d / 2 + D3Q(xi)[d,d,d] / 6
 *   exactly (Lagrange), with Q, grad Q and H exact sums at c (the cancellation between terms
 *   that keeps g flat is kept to second order) and |D3Q[d,d,d]| <= sum_j M3_j |d|^3 from a
 *   per-term bound of P_j''' over the part (rc_cull_third_bound). This is the bound that works at
 *   fluid margins; the others are kept for large parts near a dominant term.
 * Every bound must exceed a margin of 1e-9 times the sum of |h(K_j(c))| (far above double
 * rounding).
 *
 * Cost. A ball first passes a probe: g > 0 at 14 points of its sphere (from its exact list),
 * which nodes at the surface usually fail. Cells are bounded only for balls that pass it, and
 * a ball stops at its first failed cell. Two threads take nodes in chunks from one counter;
 * the cell bytes are atomics (two threads may prove one cell twice, with one result). The
 * cell grid is dense: a scene whose grid would exceed RC_CULL_MAX_CELLS per node (sparse, or
 * radii far apart) culls nothing. At most RC_CULL_MEAN_PARTS parts per node are bounded in
 * all; cells not reached then stay unproven (their balls draw). Measured on the dam-break
 * frames (47 % of the 10k frame's boxes culled for ~1.8 s of CPU, 82 % of the 100k frame's
 * for ~22 s): docs/benchmarks.md. Almost all of the cost is bounding ~100 parts per node of
 * ~40-150 terms each, mostly 0.1 R octants, which the centred form proves.
 *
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
 * boxes tie. raycast.c caches the result with the lists (per scene hash).
 */
#include "rc_cull.h"

#include "field_spec.h"
#include "xalloc.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

/* Cell side of the shared grid in units of the least support radius, and the octant levels
 * below a cell (leaf side a / 2^depth). */
#define RC_CULL_CELL 0.2
#define RC_CULL_DEPTH 2
/* The parts (cells and octants) bounded per call: at most this many per node on average, a
 * bound on the cost of any frame (the dam-break frames use 98 (1k) and 130 (10k); cells left
 * unproven when it runs out only leave their balls drawn). */
#define RC_CULL_MEAN_PARTS 256
/* The dense cell grid holds at most this many cells per node (plus 2^20). */
#define RC_CULL_MAX_CELLS 64
/* Scenes at least this large run on two threads; nodes are handed out in chunks. */
#define RC_CULL_PAR_MIN 256
#define RC_CULL_CHUNK 64

enum { CELL_UNKNOWN = 0, CELL_PROVEN = 1, CELL_FAILED = 2 };

/* min and max of finite doubles, inlined (libm's fmin/fmax are calls here). */
static inline double lo_of(double a, double b)
{
    return a < b ? a : b;
}

static inline double hi_of(double a, double b)
{
    return a > b ? a : b;
}

/* max |a z^3 + b z| over z in [0, zmax]: the end or the one critical point of the odd
 * cubic. */
static inline double cubic_abs_max(double a, double b, double zmax)
{
    double m = fabs((a * zmax * zmax + b) * zmax);
    if (a * b < 0.0) {
        double z2 = -b / (3.0 * a);
        if (z2 < zmax * zmax) {
            double z = sqrt(z2);
            m = hi_of(m, fabs((a * z2 + b) * z));
        }
    }
    return m;
}

/* Third-order bound of one term: the largest |d^3/dt^3 P(x + t v)| (|v| = 1), times R^3,
 * over points whose u lies in [umin, umax], of the term's polynomial P. With w = 1 - u and
 * zeta = R du/dt = 2 (x - p).v / R (|zeta| <= 2 sqrt(u); d2u/dt2 = 2 / R^2, d3u/dt3 = 0):
 * bounded P = K^2 - T K with K = s w^2 gives R^3 P''' = -(a zeta^3 + b zeta), a = 24 s^2 w,
 * b = 12 T s - 72 s^2 w^2, whose coefficients range over intervals as w does; |a z^3 + b z|
 * is convex in (a, b), so its largest value is at a corner of that box. Classic P = K:
 * R^3 K''' = -12 s zeta. */
double rc_cull_third_bound(int classic, double umin, double umax, double s, double T)
{
    double zmax = 2.0 * sqrt(umax);
    if (classic)
        return 12.0 * s * zmax;
    double wl = 1.0 - umax, wh = 1.0 - umin, s2 = s * s;
    double al = 24.0 * s2 * wl, ah = 24.0 * s2 * wh;
    double b1 = 12.0 * T * s - 72.0 * s2 * wl * wl, b2 = 12.0 * T * s - 72.0 * s2 * wh * wh;
    double bl = lo_of(b1, b2), bh = hi_of(b1, b2);
    if (wl < 0.0 && wh > 0.0)
        bh = 12.0 * T * s; /* b's largest value, at w = 0 */
    return hi_of(hi_of(cubic_abs_max(al, bl, zmax), cubic_abs_max(al, bh, zmax)),
                 hi_of(cubic_abs_max(ah, bl, zmax), cubic_abs_max(ah, bh, zmax)));
}

/* What the threads share: the terms, a grid of the nodes for gathering a cell's terms (side
 * max R, counting sort), and the cell grid (origin, side a, cells per axis, one byte each). */
typedef struct cull_scene {
    const double *terms; /* 8 per node: x, y, z, R^2, 1/R^2, s, R, 0 */
    const float *ball;
    const rc_lists *exact;
    double T;
    int classic;
    uint32_t n;
    double nlo[3], nside, nreach; /* node grid: origin, side, max R */
    int ndim[3];
    uint32_t *nstart, *nsorted;
    double clo[3], a; /* cell grid */
    long cdim[3];
    _Atomic unsigned char *cell;
    uint8_t *inside;
    atomic_uint next; /* the next chunk of nodes to take */
    atomic_uint culled;
    atomic_long *budget; /* parts still to bound (RC_CULL_MEAN_PARTS per node) */
} cull_scene;

/* One thread's workspace: the octant levels' term lists (RC_CULL_DEPTH + 1 of cap). */
typedef struct cull_work {
    uint32_t *scratch;
    size_t cap;
    long parts; /* parts bounded so far */
} cull_work;

/* Squared distances from node b (x, y, z first) to the box of centre c, half-sides e: the
 * nearest point (dmin2), the farthest corner (dmax2) and the centre (rc2, offset dc = c - p). */
static inline void part_reach(const double *b, const double c[3], const double e[3], double *dmin2,
                              double *dmax2, double *rc2, double dc[3])
{
    double lo = 0.0, hi = 0.0, mid = 0.0;
    for (int k = 0; k < 3; k++) {
        double v = hi_of(fabs(c[k] - b[k]) - e[k], 0.0);
        double f = fabs(b[k] - c[k]) + e[k];
        lo += v * v;
        hi += f * f;
        dc[k] = c[k] - b[k];
        mid += dc[k] * dc[k];
    }
    *dmin2 = lo;
    *dmax2 = hi;
    *rc2 = mid;
}

/* The third-order lower bound of g on the box of centre c and half-sides e, from the terms
 * idx (all of which reach it), or -INFINITY where it does not apply. q = the sum of the
 * terms' polynomials P (a lower bound of g on the box), its exact gradient and Hessian (xx,
 * yy, zz, xy, xz, yz) at c, and m3 = the sum of the terms' third-derivative bounds. Over the
 * box |d_k| <= e_k: d^T H d / 2 >= sum_k min(H_kk, 0) e_k^2 / 2 - sum_{k<l} |H_kl| e_k e_l,
 * and |D3Q(xi)[d, d, d]| <= m3 |d|^3. Computed only where the cheaper bounds fail. */
static double third_lower(const cull_scene *x, const uint32_t *idx, uint32_t cnt, const double c[3],
                          const double e[3])
{
    const double T = x->T;
    double q = x->classic ? -T : 0.0, qg[3] = {0.0, 0.0, 0.0}, qh[6] = {0.0}, m3 = 0.0;
    for (uint32_t m = 0; m < cnt; m++) {
        const double *b = x->terms + 8 * (size_t)idx[m]; /* x, y, z, R^2, 1/R^2, s, R */
        double dmin2, dmax2, rc2, dc[3];
        part_reach(b, c, e, &dmin2, &dmax2, &rc2, dc);
        const double iR2 = b[4], s = b[5];
        double umin = dmin2 * iR2, umx = dmax2 * iR2, uc = rc2 * iR2;
        /* past the support the term's field is 0: bounded P = K (K - T) <= 0 there while
         * s (u - 1)^2 <= T; classic P = K >= 0 there, so a crossing term is left out */
        int crossing = !(umx < 1.0);
        if (x->classic && crossing)
            continue;
        if (!x->classic && crossing && !(T > 0.0 && (umx - 1.0) * (umx - 1.0) * s <= T))
            return -INFINITY;
        double wp = 1.0 - uc, kp = s * wp * wp, dk = -2.0 * s * wp, d2k = 2.0 * s;
        double p0 = x->classic ? kp : kp * (kp - T);
        double p1 = x->classic ? dk : (2.0 * kp - T) * dk;
        double p2 = x->classic ? d2k : 2.0 * dk * dk + (2.0 * kp - T) * d2k;
        q += p0;
        /* grad P = P_u 2 y / R^2; Hess P = P_u 2 / R^2 I + P_uu 4 y y^T / R^4 (y = c - p) */
        double a1 = 2.0 * p1 * iR2, a2 = 4.0 * p2 * iR2 * iR2;
        for (int k = 0; k < 3; k++) {
            qg[k] += a1 * dc[k];
            qh[k] += a1 + a2 * dc[k] * dc[k];
        }
        qh[3] += a2 * dc[0] * dc[1];
        qh[4] += a2 * dc[0] * dc[2];
        qh[5] += a2 * dc[1] * dc[2];
        m3 += rc_cull_third_bound(x->classic, umin, umx, s, T) * iR2 / b[6];
    }
    double e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    for (int k = 0; k < 3; k++)
        q -= fabs(qg[k]) * e[k] - 0.5 * lo_of(qh[k], 0.0) * e[k] * e[k];
    q -= fabs(qh[3]) * e[0] * e[1] + fabs(qh[4]) * e[0] * e[2] + fabs(qh[5]) * e[1] * e[2];
    return q - m3 * e2 * sqrt(e2) / 6.0;
}

/* 1: g > 0 proven on the closed box [lo, hi]; 0: not proven. idx/cnt: the terms that may
 * reach it (a superset). */
static int prove_part(const cull_scene *x, cull_work *w, const uint32_t *idx, uint32_t cnt,
                      const double lo[3], const double hi[3], int depth)
{
    w->parts++;
    double c[3], e[3];
    for (int k = 0; k < 3; k++) {
        c[k] = 0.5 * (lo[k] + hi[k]);
        /* a hair larger than the box, so that rounding of c and e cannot leave a gap */
        e[k] = 0.5 * (hi[k] - lo[k]) * (1.0 + 1e-9);
    }
    const double T = x->T;
    uint32_t *kept = w->scratch + (size_t)depth * w->cap;
    uint32_t nk = 0;
    double g = x->classic ? -T : 0.0, gabs = T, gi = g, hlow = 0.0, grad[3] = {0.0, 0.0, 0.0};
    for (uint32_t m = 0; m < cnt; m++) {
        const double *b = x->terms + 8 * (size_t)idx[m]; /* x, y, z, R^2, 1/R^2, s, R */
        double dmin2, dmax2, rc2, dc[3];
        part_reach(b, c, e, &dmin2, &dmax2, &rc2, dc);
        if (!(dmin2 < b[3]))
            continue; /* K_j = 0 on the whole part */
        kept[nk++] = idx[m];
        const double iR2 = b[4], s = b[5];
        double umin = dmin2 * iR2, umx = dmax2 * iR2, umax = lo_of(umx, 1.0), uc = rc2 * iR2;
        double kmax = fs_kernel(umin, s), kmin = fs_kernel(umax, s), kc = fs_kernel(uc, s);
        /* grad K at c = gk (c - p); eigenvalue range of Hess K over the part */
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
    if (g <= margin)
        return 0; /* the centre is a point of the part where g is not > 0 (or barely) */
    double lin = 0.0, e2 = 0.0;
    for (int k = 0; k < 3; k++) {
        lin += fabs(grad[k]) * e[k];
        e2 += e[k] * e[k];
    }
    if (gi > margin || g - lin + 0.5 * lo_of(hlow, 0.0) * e2 > margin)
        return 1;
    if (third_lower(x, kept, nk, c, e) > margin)
        return 1;
    if (depth == RC_CULL_DEPTH)
        return 0;
    /* octants downhill of g first (along -grad g): a failing part fails sooner */
    int first = (grad[0] < 0.0) | (grad[1] < 0.0) << 1 | (grad[2] < 0.0) << 2;
    static const int flips[8] = {0, 1, 2, 4, 3, 5, 6, 7};
    for (int t = 0; t < 8; t++) {
        int o = first ^ flips[t];
        double l[3], h[3];
        for (int k = 0; k < 3; k++) {
            double mid = 0.5 * (lo[k] + hi[k]);
            l[k] = (o >> k) & 1 ? mid : lo[k];
            h[k] = (o >> k) & 1 ? hi[k] : mid;
        }
        if (!prove_part(x, w, kept, nk, l, h, depth + 1))
            return 0;
    }
    return 1;
}

/* Node grid coordinate of q along axis k, clamped (NaN gives 0). */
static inline int node_coord(const cull_scene *x, double q, int k)
{
    double v = (q - x->nlo[k]) / x->nside;
    if (!(v >= 0.0))
        return 0;
    return v >= x->ndim[k] ? x->ndim[k] - 1 : (int)v;
}

/* The state of cell (i, j, k), proving it first if unknown. */
static int cell_state(const cull_scene *x, cull_work *w, long i, long j, long k)
{
    size_t id = ((size_t)k * (size_t)x->cdim[1] + (size_t)j) * (size_t)x->cdim[0] + (size_t)i;
    int st = atomic_load_explicit(&x->cell[id], memory_order_relaxed);
    if (st != CELL_UNKNOWN)
        return st;
    if (atomic_load_explicit(x->budget, memory_order_relaxed) <= 0)
        return CELL_FAILED; /* out of budget: left unknown, its balls drawn */
    /* the box, its corners computed as neighbouring cells compute theirs (no gaps) */
    const long ijk[3] = {i, j, k};
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = x->clo[a] + (double)ijk[a] * x->a;
        hi[a] = x->clo[a] + (double)(ijk[a] + 1) * x->a;
    }
    /* gather the terms that may reach the box: the node cells within max R of it */
    int n0[3], n1[3];
    for (int a = 0; a < 3; a++) {
        n0[a] = node_coord(x, lo[a] - x->nreach, a);
        n1[a] = node_coord(x, hi[a] + x->nreach, a);
    }
    size_t cnt = 0;
    for (int pass = 0; pass < 2; pass++) {
        cnt = 0;
        for (int c2 = n0[2]; c2 <= n1[2]; c2++)
            for (int c1 = n0[1]; c1 <= n1[1]; c1++) {
                size_t row = ((size_t)c2 * (size_t)x->ndim[1] + (size_t)c1) * (size_t)x->ndim[0];
                uint32_t b = x->nstart[row + (size_t)n0[0]], e = x->nstart[row + (size_t)n1[0] + 1];
                if (pass == 1)
                    memcpy(w->scratch + (size_t)(RC_CULL_DEPTH + 1) * w->cap + cnt, x->nsorted + b,
                           (size_t)(e - b) * sizeof *x->nsorted);
                cnt += e - b;
            }
        if (pass == 0 && cnt > w->cap) {
            free(w->scratch);
            w->cap = cnt + cnt / 2;
            w->scratch = xmalloc_array((size_t)(RC_CULL_DEPTH + 2) * w->cap, sizeof *w->scratch);
        }
    }
    const uint32_t *idx = w->scratch + (size_t)(RC_CULL_DEPTH + 1) * w->cap;
    long before = w->parts;
    st = prove_part(x, w, idx, (uint32_t)cnt, lo, hi, 0) ? CELL_PROVEN : CELL_FAILED;
    atomic_fetch_sub_explicit(x->budget, w->parts - before, memory_order_relaxed);
    atomic_store_explicit(&x->cell[id], (unsigned char)st, memory_order_relaxed);
    return st;
}

/* g at the point y exactly (double), from the terms idx. */
static double g_at(const cull_scene *x, const uint32_t *idx, uint32_t cnt, const double y[3])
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
 * Nodes at the surface usually fail it, before any cell is bounded. */
static int sphere_probe(const cull_scene *x, const uint32_t *idx, uint32_t cnt, const double c[3],
                        double rad)
{
    static const double q = 0.57735026918962576;
    static const double dir[14][3] = {
        {1, 0, 0},  {-1, 0, 0}, {0, 1, 0},   {0, -1, 0}, {0, 0, 1},   {0, 0, -1},  {q, q, q},
        {q, q, -q}, {q, -q, q}, {q, -q, -q}, {-q, q, q}, {-q, q, -q}, {-q, -q, q}, {-q, -q, -q}};
    for (int d = 0; d < 14; d++) {
        double y[3];
        for (int k = 0; k < 3; k++)
            y[k] = c[k] + rad * dir[d][k];
        if (!(g_at(x, idx, cnt, y) > 0.0))
            return 0;
    }
    return 1;
}

/* 1 when every cell meeting the closed ball of node i is proven. */
static int ball_inside(const cull_scene *x, cull_work *w, uint32_t i)
{
    const double *t = x->terms + 8 * (size_t)i;
    /* a hair larger than the ball, so that rounding cannot skip a cell it touches */
    double rad = x->ball[i] * (1.0 + 1e-9), r2 = rad * rad;
    long c0[3], c1[3];
    for (int k = 0; k < 3; k++) {
        c0[k] = (long)floor((t[k] - rad - x->clo[k]) / x->a);
        c1[k] = (long)floor((t[k] + rad - x->clo[k]) / x->a);
        if (c0[k] < 0 || c1[k] >= x->cdim[k])
            return 0; /* cannot happen (the grid holds every ball); never cull then */
    }
    for (long k = c0[2]; k <= c1[2]; k++)
        for (long j = c0[1]; j <= c1[1]; j++)
            for (long i2 = c0[0]; i2 <= c1[0]; i2++) {
                /* does the cell meet the ball? (distance from the centre to the box) */
                const long ijk[3] = {i2, j, k};
                double d2 = 0.0;
                for (int a = 0; a < 3; a++) {
                    double lo = x->clo[a] + (double)ijk[a] * x->a, hi = lo + x->a;
                    double v = t[a] < lo ? lo - t[a] : (t[a] > hi ? t[a] - hi : 0.0);
                    d2 += v * v;
                }
                if (d2 > r2)
                    continue;
                if (cell_state(x, w, i2, j, k) != CELL_PROVEN)
                    return 0;
            }
    return 1;
}

static void *cull_thread(void *arg)
{
    cull_scene *x = arg;
    cull_work w;
    w.cap = x->exact->max_count > 64 ? x->exact->max_count : 64;
    w.scratch = xmalloc_array((size_t)(RC_CULL_DEPTH + 2) * w.cap, sizeof *w.scratch);
    for (;;) {
        uint32_t first = atomic_fetch_add(&x->next, RC_CULL_CHUNK);
        if (first >= x->n)
            break;
        uint32_t last = x->n - first < RC_CULL_CHUNK ? x->n : first + RC_CULL_CHUNK;
        for (uint32_t i = first; i < last; i++) {
            if (!(x->ball[i] > 0.0f))
                continue;
            const uint32_t *idx = x->exact->index + x->exact->range[2 * i];
            uint32_t cnt = x->exact->range[2 * i + 1];
            if (!sphere_probe(x, idx, cnt, x->terms + 8 * (size_t)i, x->ball[i]))
                continue;
            if (ball_inside(x, &w, i)) {
                x->inside[i] = 1; /* entries of one node: one thread writes each */
                atomic_fetch_add(&x->culled, 1u);
            }
        }
    }
    free(w.scratch);
    return NULL;
}

/* The node grid (side max R, at most ~2n + 8 cells: the side grows until it fits) and the
 * cell grid over the balls' bounds. Returns 0, or -1 when the cell grid would be too large
 * (the scene then culls nothing). */
static int cull_grids(cull_scene *x, const core_node *nodes)
{
    uint32_t n = x->n;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    double rmax = 0.0, rmin = INFINITY;
    for (uint32_t i = 0; i < n; i++) {
        const double *t = x->terms + 8 * (size_t)i;
        double b = x->ball[i] > 0.0f ? x->ball[i] : 0.0;
        for (int k = 0; k < 3; k++) {
            lo[k] = lo_of(lo[k], t[k] - b);
            hi[k] = hi_of(hi[k], t[k] + b);
        }
        rmax = hi_of(rmax, nodes[i].r);
        rmin = lo_of(rmin, nodes[i].r);
    }
    x->a = RC_CULL_CELL * rmin;
    double cells = 1.0;
    for (int k = 0; k < 3; k++) {
        if (!(isfinite(lo[k]) && isfinite(hi[k]) && x->a > 0.0))
            return -1;
        x->clo[k] = lo[k] - x->a; /* one spare cell each side */
        x->cdim[k] = (long)floor((hi[k] - x->clo[k]) / x->a) + 2;
        cells *= (double)x->cdim[k];
    }
    if (!(cells <= (double)RC_CULL_MAX_CELLS * n + 1048576.0))
        return -1;
    x->cell = xmalloc_array((size_t)cells, sizeof *x->cell);
    for (size_t c = 0; c < (size_t)cells; c++)
        atomic_init(&x->cell[c], CELL_UNKNOWN);
    /* node grid of side max R / 2 (fewer candidates than a side of max R); a box's terms lie
     * in the node cells within max R of it */
    x->nreach = rmax * (1.0 + 1e-9); /* a hair more: rounding cannot drop a term */
    double side = 0.5 * rmax, ncells;
    for (;;) {
        ncells = 1.0;
        for (int k = 0; k < 3; k++) {
            x->nlo[k] = lo[k];
            x->ndim[k] = (int)floor((hi[k] - lo[k]) / side) + 1;
            ncells *= x->ndim[k];
        }
        if (ncells <= 2.0 * n + 8.0)
            break;
        side *= 1.5;
    }
    x->nside = side;
    x->nstart = xmalloc_array((size_t)ncells + 1, sizeof *x->nstart);
    x->nsorted = xmalloc_array(n, sizeof *x->nsorted);
    uint32_t *cell_of = xmalloc_array(n, sizeof *cell_of);
    memset(x->nstart, 0, ((size_t)ncells + 1) * sizeof *x->nstart);
    for (uint32_t i = 0; i < n; i++) {
        const double *t = x->terms + 8 * (size_t)i;
        size_t c =
            ((size_t)node_coord(x, t[2], 2) * (size_t)x->ndim[1] + (size_t)node_coord(x, t[1], 1)) *
                (size_t)x->ndim[0] +
            (size_t)node_coord(x, t[0], 0);
        cell_of[i] = (uint32_t)c;
        x->nstart[c + 1]++;
    }
    for (size_t c = 0; c < (size_t)ncells; c++)
        x->nstart[c + 1] += x->nstart[c];
    uint32_t *fill = xmalloc_array((size_t)ncells, sizeof *fill);
    memcpy(fill, x->nstart, (size_t)ncells * sizeof *fill);
    for (uint32_t i = 0; i < n; i++)
        x->nsorted[fill[cell_of[i]]++] = i;
    free(fill);
    free(cell_of);
    return 0;
}

uint32_t rc_cull_interior(const core_node *nodes, const float *ball, const rc_lists *exact,
                          float threshold, core_field field, uint8_t *inside)
{
    uint32_t n = exact->nodes;
    memset(inside, 0, n);
    if (n == 0)
        return 0;
    cull_scene x;
    memset(&x, 0, sizeof x);
    x.ball = ball;
    x.exact = exact;
    x.T = threshold;
    x.classic = field == CORE_FIELD_CLASSIC;
    x.n = n;
    x.inside = inside;
    double *terms = xmalloc_array((size_t)n * 8, sizeof *terms);
    for (uint32_t i = 0; i < n; i++) {
        double *t = terms + 8 * (size_t)i, r = nodes[i].r;
        t[0] = nodes[i].x;
        t[1] = nodes[i].y;
        t[2] = nodes[i].z;
        t[3] = r * r;
        t[4] = 1.0 / (r * r);
        t[5] = nodes[i].s;
        t[6] = r;
        t[7] = 0.0;
    }
    x.terms = terms;
    uint32_t culled = 0;
    atomic_long budget;
    if (cull_grids(&x, nodes) == 0) {
        atomic_init(&x.next, 0u);
        atomic_init(&x.culled, 0u);
        atomic_init(&budget, (long)RC_CULL_MEAN_PARTS * (long)n);
        x.budget = &budget;
        pthread_t th;
        int two = n >= RC_CULL_PAR_MIN && pthread_create(&th, NULL, cull_thread, &x) == 0;
        cull_thread(&x);
        if (two)
            pthread_join(th, NULL);
        culled = atomic_load(&x.culled);
    }
    free(x.cell);
    free(x.nstart);
    free(x.nsorted);
    free(terms);
    return culled;
}
