/* rc_tiles.c: screen-tile candidate lists for the ray caster's default path (rc_opts.pixel_lists
 * = RC_PATH_TILES; the walk is shaders/rc_pixel.comp with RC_TILES, docs/raycast.md "Screen
 * tiles").
 *
 * Idea. Instead of rasterising every ball's footprint into per-pixel linked lists (atomics,
 * then an O(n) selection per candidate taken), the CPU bins the drawn balls into tiles of
 * size x size pixels, each tile's list in front-to-back order of a lower bound of the ray's
 * entry into the ball; a compute workgroup per tile then walks that list per pixel and stops
 * as soon as the bound passes the nearest crossing found. So the balls behind the surface,
 * nearly all of a fluid frame's, are never touched.
 *
 * The two bounds. A pixel's ray is eye + t d with d a unit vector (rc_ray.glsl's pixel_ray
 * normalises D), so t is the distance from the eye, and ball_segment's entry t0 is either 0
 * (eye inside) or the distance to a point on the ball's sphere: t0 >= |p - eye| - rho for
 * every pixel, and likewise its exit t1 <= |p - eye| + rho. The keys are those two numbers
 * widened by 1e-5 (|p - eye| + rho), far above the float error of the shader's t0 and t1
 * near the centre ray (elsewhere t0 exceeds the bound by much more than that).
 *
 * Order. The balls come in the order of raycast.c's box sort (by a quantised distance, so
 * not exactly by key). Each entry carries the smallest entry key of every ball from it to the
 * end of that order (a suffix minimum): non-decreasing along every tile's list and a lower
 * bound of every later entry's t0, which is what the walk's stop needs. For the water
 * preset's exit cast, walked from the back, each entry carries the largest exit key of every
 * ball up to it (a prefix maximum): an upper bound of every earlier entry's t1. With one
 * radius per frame (the simulator's) and the sort's order the two are nearly the keys
 * themselves, so one binning serves both casts.
 *
 * Footprint. A ball lying wholly in front of the eye plane (c = (p - eye) . f > 1.001 rho)
 * covers the pixel rectangle of rc_quad.vert's tangent construction, padded by a pixel; any
 * other ball that reaches in front of the eye covers the whole view, and one wholly behind
 * it none. Every pixel whose ray meets the ball therefore lies in a tile that lists it.
 *
 * Cells. A rectangle is loose: a round ball leaves the corners of its outer tiles empty, an
 * elongated kernel seen at a slant most of them. So with cells set (rc_set_tile_masks; off by
 * default, since on llvmpipe it halved the entries tested but saved no measurable time, and
 * the binning costs about three times as much) each entry also carries a mask of the
 * tile's 2 x 4 cells of size/2 x size/4 pixels (bit 2 row + column, in the node word's top
 * 8 bits) that the footprint reaches: the cells holding a pixel whose centre lies within a
 * pixel, in x and in y, of the ball's silhouette (the conic of the rays that meet the sphere
 * or the ellipsoid, in double), the same padding as the rectangle's. A tile whose mask is
 * empty gets no entry. The walk skips an entry whose mask lacks its pixel's cell, before the
 * ball test (docs/raycast.md, "Footprint masks"); the cells are the walk's SIMD groups of
 * 4 x 2 pixels (8 x 8 tiles) or hold whole groups (16 x 16), so a group skips together.
 * Node indices then have 24 bits; a frame with a larger one gets no masks (rc_tiles.masks).
 *
 * Cost: a count pass, a prefix sum and a fill over the drawn balls' tile rectangles, the two
 * passes split over two threads by halves of the sort's order (each half counts into its
 * own array; the first half's entries of a tile go before the second's); the buffers are
 * kept and grown, never freed between frames. Without cells, a caller may hand each ball's
 * keys and rectangle in (rc_tiles.pre, made by rc_tiles_ball_of: the box sort makes them with
 * its distances, in node order, and shares the reach); the count pass then only copies them,
 * and the numbers are the same. */
#include "bc_assert.h"
#include "rc_tiles.h"
#include "xalloc.h"

#include <math.h>
#include <pthread.h>
#include <string.h>

/* Below this many drawn balls the binning runs on one thread: on the 10k frame two were
 * slower (best of 150: 0.79 against 0.71 ms), on the 100k frame faster (6.3 against 8.9 ms
 * at 1280x720, 6.5 against 7.7 at 640x480; loaded machine, docs/raycast.md). */
#define RC_TILES_PAR_MIN 32768u

/* The count pass reads the nodes and radii in the sort's order, i.e. scattered over memory:
 * one cache miss each per ball, which made it latency-bound. They are prefetched this many
 * balls ahead. */
#define RC_TILES_AHEAD 16u

/* Grows *p to at least n elements of size sz (never shrinks). */
static void grow(void **p, size_t *cap, size_t n, size_t sz)
{
    if (*cap >= n)
        return;
    size_t c = n + n / 4 + 16;
    *p = xrealloc_array(*p, c, sz);
    *cap = c;
}

static rc_tiles_axis axis_of(const float e[3], const float d0[3], int n)
{
    rc_tiles_axis x;
    x.el = sqrt((double)e[0] * e[0] + (double)e[1] * e[1] + (double)e[2] * e[2]);
    for (int k = 0; k < 3; k++)
        x.u[k] = e[k] / x.el;
    x.off = ((double)d0[0] * e[0] + (double)d0[1] * e[1] + (double)d0[2] * e[2]) / (x.el * x.el);
    x.n = n;
    return x;
}

void rc_tiles_geom_of(rc_tiles_geom *g, const double eye[3], const rc_view *v, int width,
                      int height, int size)
{
    memset(g, 0, sizeof *g); /* the padding too: geometries are compared bytewise */
    /* the view direction as rc_quad.vert derives it: normalise(Dx x Dy), towards D0 */
    double f[3] = {(double)v->dx[1] * v->dy[2] - (double)v->dx[2] * v->dy[1],
                   (double)v->dx[2] * v->dy[0] - (double)v->dx[0] * v->dy[2],
                   (double)v->dx[0] * v->dy[1] - (double)v->dx[1] * v->dy[0]};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    double sgn = f[0] * v->d0[0] + f[1] * v->d0[1] + f[2] * v->d0[2] < 0.0 ? -1.0 : 1.0;
    for (int k = 0; k < 3; k++) {
        g->f[k] = f[k] * (sgn / fl);
        g->eye[k] = eye[k];
    }
    g->ax = axis_of(v->dx, v->d0, width);
    g->ay = axis_of(v->dy, v->d0, height);
    g->width = width;
    g->height = height;
    g->size = size;
    g->nx = (width + size - 1) / size;
    g->ny = (height + size - 1) / size;
}

int rc_tiles_geom_fits(const rc_tiles_geom *g)
{
    return g->nx <= 65535 && g->ny <= 65535;
}

/* The pixel range [lo, hi] (inclusive, may be empty: lo > hi) along axis x of the ball at V
 * from the eye, radius rho, depth c = V . f (f the unit view direction), as rc_quad.vert
 * computes it, padded by a pixel. Returns 0, or -1 when the tangents do not exist (the ball
 * reaches the eye plane) or are not finite. */
static int axis_range(const double V[3], double rho, double c, const rc_tiles_axis *x, int *lo,
                      int *hi)
{
    double a = V[0] * x->u[0] + V[1] * x->u[1] + V[2] * x->u[2];
    double den = c * c - rho * rho;
    if (!(c > 1.001 * rho) || !(den > 0.0) || !(x->el > 0.0))
        return -1;
    double L = sqrt(a * a + den), inv = 1.0 / (den * x->el);
    double x0 = (a * c - rho * L) * inv - x->off - 1.0;
    double x1 = (a * c + rho * L) * inv - x->off + 1.0;
    if (!isfinite(x0) || !isfinite(x1))
        return -1;
    /* pixel i's centre is at i + 0.5: the pixels with a centre in [x0, x1] */
    double i0 = ceil(x0 - 0.5), i1 = floor(x1 - 0.5);
    int n = x->n;
    *lo = i0 < 0.0 ? 0 : (i0 > n ? n : (int)i0);
    *hi = i1 > n - 1.0 ? n - 1 : (i1 < -1.0 ? -1 : (int)i1);
    return 0;
}

/* axis_range for the ellipsoid {(x - p)^T P^-1 (x - p) <= 1} at V from the eye (P its dual
 * matrix, 6 doubles). A plane through the eye with normal n = e - X f (e the axis, f the view
 * direction) holds the screen line x / z = X; it touches the ellipsoid where
 * n . V = +-sqrt(n^T P n), a quadratic in X whose two roots are the range's ends (the dual
 * quadric's tangents: for P = rho^2 I they are axis_range's). Returns -1 when the ellipsoid
 * reaches the eye plane (c <= 1.001 sqrt(f^T P f)) or the ends are not finite. pff is
 * f^T P f, the same for both axes (dual_pff), computed once. */
static int axis_range_dual(const double V[3], const double *P, double c, const double f[3],
                           double pff, const rc_tiles_axis *x, int *lo, int *hi)
{
    const double *e = x->u;
    double Pe[3] = {P[0] * e[0] + P[1] * e[1] + P[2] * e[2],
                    P[1] * e[0] + P[3] * e[1] + P[4] * e[2],
                    P[2] * e[0] + P[4] * e[1] + P[5] * e[2]};
    double pee = e[0] * Pe[0] + e[1] * Pe[1] + e[2] * Pe[2];
    double pef = f[0] * Pe[0] + f[1] * Pe[1] + f[2] * Pe[2];
    double a = V[0] * e[0] + V[1] * e[1] + V[2] * e[2];
    double A = c * c - pff, B = a * c - pef, C = a * a - pee;
    if (!(pff >= 0.0) || !(c > 1.001 * sqrt(pff)) || !(A > 0.0) || !(x->el > 0.0))
        return -1;
    double disc = B * B - A * C;
    double L = sqrt(disc > 0.0 ? disc : 0.0), inv = 1.0 / (A * x->el);
    double x0 = (B - L) * inv - x->off - 1.0;
    double x1 = (B + L) * inv - x->off + 1.0;
    if (!isfinite(x0) || !isfinite(x1))
        return -1;
    double i0 = ceil(x0 - 0.5), i1 = floor(x1 - 0.5);
    int n = x->n;
    *lo = i0 < 0.0 ? 0 : (i0 > n ? n : (int)i0);
    *hi = i1 > n - 1.0 ? n - 1 : (i1 < -1.0 ? -1 : (int)i1);
    return 0;
}

/* f^T P f for axis_range_dual: the ellipsoid's squared half-depth along the view. */
static double dual_pff(const double *P, const double f[3])
{
    double Pf[3] = {P[0] * f[0] + P[1] * f[1] + P[2] * f[2],
                    P[1] * f[0] + P[3] * f[1] + P[4] * f[2],
                    P[2] * f[0] + P[4] * f[1] + P[5] * f[2]};
    return f[0] * Pf[0] + f[1] * Pf[1] + f[2] * Pf[2];
}

/* A ball's silhouette on the screen: q(x, y) = a x^2 + 2 b x y + c y^2 + 2 d x + 2 e y + f in
 * the pixel coordinates of D = d0 + x dx + y dy (rc_ray.glsl's pixel_ray before it
 * normalises; rows from the top, centres at + 0.5), q <= 0 where the ray meets the ball;
 * with the ends of its extent and the heights of its leftmost and rightmost points. */
typedef struct bin_conic {
    double a, b, c, d, e, f;
    double ylo, yhi, yl, yr; /* the extent in y; the heights of the leftmost, rightmost points */
    double xlo, xhi;         /* the extent in x */
    double ia, al, by, c0;   /* 1 / a, and the discriminant in x: -al y^2 + 2 by y + c0 */
} bin_conic;

/* The ray along D meets {(x - V)^T M (x - V) <= 1} (V from the eye) iff
 * (D^T M V)^2 >= (V^T M V - 1) D^T M D; q is the difference with the sign that makes the
 * inside negative, as a quadratic in (x, y). base holds dx, dy, d0 (the view's floats, 3
 * each);
 * M is symmetric (xx xy xz yy yz zz). Returns 0, or -1 when the eye is not outside or the
 * silhouette is not a finite ellipse (then the caller keeps the whole rectangle). */
static int conic_of(const double V[3], const double M[6], const double base[9], bin_conic *q)
{
    double w[3] = {M[0] * V[0] + M[1] * V[1] + M[2] * V[2], M[1] * V[0] + M[3] * V[1] + M[4] * V[2],
                   M[2] * V[0] + M[4] * V[1] + M[5] * V[2]};
    double s = w[0] * V[0] + w[1] * V[1] + w[2] * V[2] - 1.0;
    if (!(s > 0.0))
        return -1;
    double Mb[3][3], h[3], K[3][3];
    for (int i = 0; i < 3; i++) {
        const double *u = base + 3 * i;
        Mb[i][0] = M[0] * u[0] + M[1] * u[1] + M[2] * u[2];
        Mb[i][1] = M[1] * u[0] + M[3] * u[1] + M[4] * u[2];
        Mb[i][2] = M[2] * u[0] + M[4] * u[1] + M[5] * u[2];
        h[i] = w[0] * u[0] + w[1] * u[1] + w[2] * u[2];
    }
    for (int i = 0; i < 3; i++)
        for (int j = i; j < 3; j++)
            K[i][j] = s * (base[3 * i] * Mb[j][0] + base[3 * i + 1] * Mb[j][1] +
                           base[3 * i + 2] * Mb[j][2]) -
                      h[i] * h[j];
    q->a = K[0][0], q->b = K[0][1], q->c = K[1][1];
    q->d = K[0][2], q->e = K[1][2], q->f = K[2][2];
    double al = q->a * q->c - q->b * q->b;
    if (!(q->a > 0.0) || !(q->c > 0.0) || !(al > 0.0))
        return -1;
    /* the extent in y: the roots of the discriminant of q in x, and in x likewise; the
     * leftmost and rightmost points lie on dq/dy = 0, i.e. y = -(b x + e) / c */
    double by = q->b * q->d - q->a * q->e, bx = q->b * q->e - q->c * q->d;
    double ry = by * by + al * (q->d * q->d - q->a * q->f);
    double rx = bx * bx + al * (q->e * q->e - q->c * q->f);
    if (!(ry >= 0.0) || !(rx >= 0.0))
        return -1;
    double hy = sqrt(ry) / al, hx = sqrt(rx) / al, yc = by / al, xc = bx / al;
    q->ylo = yc - hy;
    q->yhi = yc + hy;
    q->xlo = xc - hx;
    q->xhi = xc + hx;
    q->yl = -(q->b * q->xlo + q->e) / q->c;
    q->yr = -(q->b * q->xhi + q->e) / q->c;
    q->ia = 1.0 / q->a;
    q->al = al;
    q->by = by;
    q->c0 = q->d * q->d - q->a * q->f;
    return isfinite(q->ylo) && isfinite(q->yhi) && isfinite(q->xlo) && isfinite(q->xhi) &&
                   isfinite(q->yl) && isfinite(q->yr) && isfinite(q->ia)
               ? 0
               : -1;
}

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* The columns [*lo, *hi] (pixel indices, maybe empty: lo > hi) of the pixels whose centre
 * lies within a pixel, in x and in y, of a point of q's ellipse, among the rows r0..r1:
 * the ellipse's x extent over the padded band y in [r0 - 0.5, r1 + 1.5], widened by a
 * pixel. The band's ellipse is convex, its left edge a convex function of y (least at the
 * leftmost point's height, or at the band's end nearest it), its right edge concave. */
static void conic_cols(const bin_conic *q, int r0, int r1, int *lo, int *hi)
{
    /* a hair of margin beyond the pixel, for the double rounding of the ends */
    double ya = fmax(r0 - 0.5, q->ylo - 1e-6), yb = fmin(r1 + 1.5, q->yhi + 1e-6);
    *lo = 0;
    *hi = -1;
    if (!(ya <= yb))
        return;
    /* the ends where the band holds the leftmost or rightmost point need no root; where
     * both heights clamp to the same end of the band one root serves both */
    double yL = clampd(q->yl, ya, yb), yR = clampd(q->yr, ya, yb), xl = q->xlo, xr = q->xhi;
    double sl = 0.0, sr = 0.0;
    if (yL != q->yl || yR != q->yr) {
        double dl = -q->al * yL * yL + 2.0 * q->by * yL + q->c0;
        sl = sqrt(dl > 0.0 ? dl : 0.0);
        sr = sl;
        if (yR != yL) {
            double dr = -q->al * yR * yR + 2.0 * q->by * yR + q->c0;
            sr = sqrt(dr > 0.0 ? dr : 0.0);
        }
    }
    if (yL != q->yl)
        xl = (-(q->b * yL + q->d) - sl) * q->ia;
    if (yR != q->yr)
        xr = (-(q->b * yR + q->d) + sr) * q->ia;
    double i0 = ceil(xl - 1.5 - 1e-6), i1 = floor(xr + 0.5 + 1e-6);
    if (!(i0 <= i1) || i1 < 0.0 || i0 > 2147483647.0)
        return;
    *lo = i0 < 0.0 ? 0 : (int)i0;
    *hi = i1 > 2147483647.0 ? 2147483647 : (int)i1;
}

/* The inverse of a symmetric 3 x 3 matrix (xx xy xz yy yz zz), by its adjugate; -1 when it
 * is singular or not finite. */
static int sym3_inverse(const double P[6], double M[6])
{
    double c00 = P[3] * P[5] - P[4] * P[4], c01 = P[2] * P[4] - P[1] * P[5],
           c02 = P[1] * P[4] - P[2] * P[3];
    double det = P[0] * c00 + P[1] * c01 + P[2] * c02;
    if (!(det != 0.0) || !isfinite(det))
        return -1;
    double inv = 1.0 / det;
    M[0] = c00 * inv;
    M[1] = c01 * inv;
    M[2] = c02 * inv;
    M[3] = (P[0] * P[5] - P[2] * P[2]) * inv;
    M[4] = (P[1] * P[2] - P[0] * P[4]) * inv;
    M[5] = (P[0] * P[3] - P[1] * P[1]) * inv;
    return 0;
}

/* G G / rho^2 from a node's 8 floats (G, rho^2, s: rc_prepare.c), the matrix of its
 * iso-ellipsoid {(x - p)^T M (x - p) <= 1}; -1 without one (rho^2 not positive). */
static int ellipsoid_matrix(const float g[8], double M[6])
{
    double a = g[0], b = g[1], c = g[2], d = g[3], e = g[4], f = g[5], r2 = g[6];
    if (!(r2 > 0.0))
        return -1;
    M[0] = (a * a + b * b + c * c) / r2;
    M[1] = (a * b + b * d + c * e) / r2;
    M[2] = (a * c + b * e + c * f) / r2;
    M[3] = (b * b + d * d + e * e) / r2;
    M[4] = (b * c + d * e + e * f) / r2;
    M[5] = (c * c + e * e + f * f) / r2;
    return 0;
}

/* One thread's share of the binning: the drawn balls order[k0, k1). */
typedef struct bin_job {
    rc_tiles *t;
    const core_node *nodes;
    const float *ball;
    const uint32_t *order;
    const rc_tiles_geom *g;
    const rc_tiles_ball *pre; /* per node, its record (rc_tiles_ball_of), or NULL */
    double base[9];           /* dx, dy, d0: a pixel's D = d0 + x dx + y dy */
    int exit_keys;
    int q;    /* which share: its cell masks are t->cellm[q] */
    int wide; /* a node index of the share does not fit 24 bits */
    uint32_t k0, k1;
    uint32_t *cnt; /* ntile counts, then this share's fill cursors */
} bin_job;

double rc_tiles_reach(const double dual[6], const float aniso[8], const double V[3], double dist,
                      double ball)
{
    const float *g = aniso;
    double rho2 = g[6];
    if (!(rho2 > 0.0) || !(dist > 0.0))
        return ball;
    double n[3] = {V[0] / dist, V[1] / dist, V[2] / dist};
    double hq = dual[0] * n[0] * n[0] + dual[3] * n[1] * n[1] + dual[5] * n[2] * n[2] +
                2.0 * (dual[1] * n[0] * n[1] + dual[2] * n[0] * n[2] + dual[4] * n[1] * n[2]);
    /* The shader widens u by du = 8 eps sqrt(umin) |G (c - eye)| (sqrt(umin) <= 1.01 on every
     * segment it keeps) against a float umin off by about as much, so its segment lies in
     * {u <= rho^2 + 2 du}: the support function of that ellipsoid along n, with twice the
     * widening again as margin. */
    double gx = g[0] * V[0] + g[1] * V[1] + g[2] * V[2],
           gy = g[1] * V[0] + g[3] * V[1] + g[4] * V[2],
           gz = g[2] * V[0] + g[4] * V[1] + g[5] * V[2];
    double wu = 4.0 * 8.0 * 1.1920929e-7 * 1.01 * sqrt(gx * gx + gy * gy + gz * gz);
    double h = sqrt(hq * (1.0 + wu / rho2)) * (1.0 + 1e-6);
    return h < ball ? h : ball; /* NaN (a singular G) gives the sphere's */
}

/* A ball's keys and its pixel rectangle px = x0 x1 y0 y1 (inclusive; empty when x1 < x0 or
 * y1 < y0), *whole when it reaches the eye plane (the rectangle is then the whole view); V
 * gets the centre less the eye, *c its depth. Returns the distance less the reach. */
static inline double ball_keys(const rc_tiles_geom *g, const core_node *a, double rho,
                               const double *dual, const float *aniso, double V[3], double *c,
                               float *kin_out, float *kout_out, int px[4], int *whole)
{
    const double *eye = g->eye, *f = g->f;
    V[0] = a->x - eye[0];
    V[1] = a->y - eye[1];
    V[2] = a->z - eye[2];
    double dist = sqrt(V[0] * V[0] + V[1] * V[1] + V[2] * V[2]);
    double slack = 1e-5 * (dist + rho);
    double kin = dist - rho - slack, kout = dist + rho + slack, reach = rho;
    if (dual && aniso) {
        /* the ellipsoid's reach h towards the eye: t0 >= dist - h; t1 = |x - eye| with
         * (x - eye) . V / dist <= dist + h and x within rho of the centre */
        double h = rc_tiles_reach(dual, aniso, V, dist, rho);
        double ko = sqrt((dist + h) * (dist + h) + rho * rho) + slack;
        kin = dist - h - slack;
        kout = ko < kout ? ko : kout;
        reach = h;
    }
    *kin_out = (float)(kin > 0.0 ? kin : 0.0);
    *kout_out = (float)kout;
    *c = V[0] * f[0] + V[1] * f[1] + V[2] * f[2];
    *whole = 0;
    double pff = dual ? dual_pff(dual, f) : 0.0;
    if (!(*c + 1.001 * rho > 0.0) && isfinite(*c)) {
        px[0] = px[2] = 0; /* wholly behind the eye plane: seen by no pixel */
        px[1] = px[3] = -1;
    } else if (dual ? axis_range_dual(V, dual, *c, f, pff, &g->ax, &px[0], &px[1]) < 0 ||
                          axis_range_dual(V, dual, *c, f, pff, &g->ay, &px[2], &px[3]) < 0
                    : axis_range(V, rho, *c, &g->ax, &px[0], &px[1]) < 0 ||
                          axis_range(V, rho, *c, &g->ay, &px[2], &px[3]) < 0) {
        px[0] = px[2] = 0; /* reaches the eye plane: the whole view */
        px[1] = g->width - 1;
        px[3] = g->height - 1;
        *whole = 1;
    }
    return dist - reach;
}

double rc_tiles_ball_of(const rc_tiles_geom *g, const core_node *a, double ball, const double *dual,
                        const float *aniso, rc_tiles_ball *out)
{
    double V[3], c;
    int px[4], whole;
    double d = ball_keys(g, a, ball, dual, aniso, V, &c, &out->kin, &out->kout, px, &whole);
    if (px[1] < px[0] || px[3] < px[2]) {
        out->rect[0] = 1; /* in no tile */
        out->rect[1] = out->rect[2] = out->rect[3] = 0;
    } else {
        out->rect[0] = (uint16_t)(px[0] / g->size);
        out->rect[1] = (uint16_t)(px[2] / g->size);
        out->rect[2] = (uint16_t)(px[1] / g->size);
        out->rect[3] = (uint16_t)(px[3] / g->size);
    }
    return d;
}

/* bin_count from the caller's records (t->pre, no cells): the share's keys and rectangles
 * copied in the sort's order and counted. */
static void bin_count_pre(bin_job *j)
{
    rc_tiles *t = j->t;
    const uint32_t nx = (uint32_t)t->nx;
    for (uint32_t k = j->k0; k < j->k1; k++) {
        if (k + RC_TILES_AHEAD < j->k1)
            __builtin_prefetch(&j->pre[j->order[k + RC_TILES_AHEAD]]);
        const rc_tiles_ball *b = &j->pre[j->order[k]];
        uint32_t *rc = t->rect + 4 * (size_t)k;
        t->kin[k] = b->kin;
        t->kout[k] = b->kout;
        for (int e = 0; e < 4; e++)
            rc[e] = b->rect[e];
        if (rc[2] < rc[0])
            continue;
        for (uint32_t ty = rc[1]; ty <= rc[3]; ty++)
            for (uint32_t tx = rc[0]; tx <= rc[2]; tx++)
                j->cnt[ty * nx + tx]++;
    }
}

/* Keys and tile rectangles of the share's balls, counted into job->cnt (zeroed here). */
static void *bin_count(void *arg)
{
    bin_job *j = arg;
    rc_tiles *t = j->t;
    const int size = t->size;
    memset(j->cnt, 0, (size_t)t->nx * t->ny * sizeof *j->cnt);
    if (j->pre) {
        bin_count_pre(j);
        return NULL;
    }
    for (uint32_t k = j->k0; k < j->k1; k++) {
        uint32_t i = j->order[k];
        if (k + RC_TILES_AHEAD < j->k1) {
            uint32_t ia = j->order[k + RC_TILES_AHEAD];
            __builtin_prefetch(&j->nodes[ia]);
            __builtin_prefetch(&j->ball[ia]);
            if (t->dual && t->aniso) { /* 48 and 32 bytes: up to two lines and one */
                __builtin_prefetch(t->dual + 6 * (size_t)ia);
                __builtin_prefetch(t->dual + 6 * (size_t)ia + 5);
                __builtin_prefetch(t->aniso + 8 * (size_t)ia);
            }
        }
        double V[3], c, rho = j->ball[i];
        int px[4], whole;
        ball_keys(j->g, &j->nodes[i], rho, t->dual ? t->dual + 6 * (size_t)i : NULL,
                  t->aniso ? t->aniso + 8 * (size_t)i : NULL, V, &c, &t->kin[k], &t->kout[k], px,
                  &whole);
        int x0 = px[0], x1 = px[1], y0 = px[2], y1 = px[3];
        uint32_t *rc = t->rect + 4 * (size_t)k;
        if (x1 < x0 || y1 < y0) { /* rect x1 < x0: in no tile */
            rc[0] = 1;
            rc[2] = 0;
            continue;
        }
        rc[0] = (uint32_t)(x0 / size);
        rc[1] = (uint32_t)(y0 / size);
        rc[2] = (uint32_t)(x1 / size);
        rc[3] = (uint32_t)(y1 / size);
        if (!t->cells) {
            for (uint32_t ty = rc[1]; ty <= rc[3]; ty++)
                for (uint32_t tx = rc[0]; tx <= rc[2]; tx++)
                    j->cnt[ty * (uint32_t)t->nx + tx]++;
            continue;
        }
        j->wide |= i > RC_TILES_NODE_BITS;
        /* the silhouette: the sphere's, or the ellipsoid's {|G (x - p)|^2 <= rho^2} from the
         * shader's float G (else from the inverse of its dual matrix) */
        bin_conic q = {0};
        double M[6] = {1.0 / (rho * rho), 0.0, 0.0, 1.0 / (rho * rho), 0.0, 1.0 / (rho * rho)};
        int have = !whole;
        if (have && t->dual)
            have = (t->aniso ? ellipsoid_matrix(t->aniso + 8 * (size_t)i, M)
                             : sym3_inverse(t->dual + 6 * (size_t)i, M)) == 0;
        have = have && conic_of(V, M, j->base, &q) == 0;
        /* each tile's cell mask, in the fill's order, into this share's array */
        size_t len = t->cellm_len[j->q];
        size_t need = (size_t)(rc[2] - rc[0] + 1) * (rc[3] - rc[1] + 1);
        grow((void **)&t->cellm[j->q], &t->cellm_cap[j->q], len + need, 1);
        uint8_t *mk = t->cellm[j->q] + len;
        t->cellm_len[j->q] = len + need;
        const int cw = size / 2, ch = size / 4;
        for (uint32_t ty = rc[1]; ty <= rc[3]; ty++) {
            int cl[4], cr[4]; /* per row of cells, the columns the footprint reaches */
            for (int cy = 0; cy < 4; cy++) {
                int r0 = (int)ty * size + cy * ch, r1 = r0 + ch - 1;
                r0 = r0 < y0 ? y0 : r0;
                r1 = r1 > y1 ? y1 : r1;
                cl[cy] = x0;
                cr[cy] = r0 <= r1 ? x1 : x0 - 1;
                if (have && r0 <= r1) {
                    int lo, hi;
                    conic_cols(&q, r0, r1, &lo, &hi);
                    cl[cy] = lo > x0 ? lo : x0;
                    cr[cy] = hi < x1 ? hi : x1;
                }
            }
            for (uint32_t tx = rc[0]; tx <= rc[2]; tx++) {
                unsigned m = 0;
                for (int cy = 0; cy < 4; cy++)
                    for (int cx = 0; cx < 2; cx++) {
                        int c0 = (int)tx * size + cx * cw, c1 = c0 + cw - 1;
                        m |= (unsigned)(cl[cy] <= cr[cy] && cl[cy] <= c1 && cr[cy] >= c0)
                             << (2 * cy + cx);
                    }
                *mk++ = (uint8_t)m;
                j->cnt[ty * (uint32_t)t->nx + tx] += m != 0;
            }
        }
    }
    return NULL;
}

/* Fills the share's entries from its cursors, in the sort's order. */
static void *bin_fill(void *arg)
{
    bin_job *j = arg;
    rc_tiles *t = j->t;
    uint32_t *dst = t->dst;
    const uint8_t *mk = t->cells ? t->cellm[j->q] : NULL; /* NULL: every tile, no masks */
    const int shift = t->masks ? RC_TILES_MASK_SHIFT : 32;
    for (uint32_t k = j->k0; k < j->k1; k++) {
        const uint32_t *rc = t->rect + 4 * (size_t)k;
        if (rc[2] < rc[0])
            continue;
        uint32_t kbits;
        memcpy(&kbits, &t->kin[k], 4);
        for (uint32_t ty = rc[1]; ty <= rc[3]; ty++)
            for (uint32_t tx = rc[0]; tx <= rc[2]; tx++) {
                uint32_t m = mk ? *mk++ : 0xFFu;
                if (!m)
                    continue; /* the footprint misses every cell of the tile */
                uint32_t p = j->cnt[ty * (uint32_t)t->nx + tx]++;
                dst[2 * (size_t)p] = j->order[k] | (shift < 32 ? m << shift : 0u);
                dst[2 * (size_t)p + 1] = kbits;
                if (j->exit_keys)
                    t->exit_key[p] = t->kout[k];
            }
    }
    return NULL;
}

/* Runs fn on both jobs, the second on its own thread when two; one thread if it cannot
 * start (the result is the same). */
static void run_two(void *(*fn)(void *), bin_job jobs[2], int two)
{
    pthread_t th;
    int started = two && pthread_create(&th, NULL, fn, &jobs[1]) == 0;
    fn(&jobs[0]);
    if (started)
        pthread_join(th, NULL);
    else if (two)
        fn(&jobs[1]);
}

void rc_tiles_build(rc_tiles *t, const core_node *nodes, const float *ball, const uint32_t *order,
                    uint32_t m, const double eye[3], const rc_view *v, int width, int height,
                    int size, int exit_keys)
{
    rc_tiles_build_into(t, nodes, ball, order, m, eye, v, width, height, size, exit_keys, NULL,
                        NULL);
}

void rc_tiles_build_into(rc_tiles *t, const core_node *nodes, const float *ball,
                         const uint32_t *order, uint32_t m, const double eye[3], const rc_view *v,
                         int width, int height, int size, int exit_keys,
                         uint32_t *(*room)(void *ctx, size_t entries), void *ctx)
{
    BC_ASSERT(size > 0 && width > 0 && height > 0);
    t->size = size;
    t->nx = (width + size - 1) / size;
    t->ny = (height + size - 1) / size;
    size_t ntile = (size_t)t->nx * t->ny;
    grow((void **)&t->off, &t->off_cap, ntile + 1, sizeof *t->off);
    grow((void **)&t->fill, &t->fill_cap, 2 * ntile, sizeof *t->fill);
    grow((void **)&t->rect, &t->rect_cap, (size_t)m * 4 + 4, sizeof *t->rect);
    grow((void **)&t->kin, &t->kin_cap, (size_t)m + 1, sizeof *t->kin);
    grow((void **)&t->kout, &t->kout_cap, (size_t)m + 1, sizeof *t->kout);

    rc_tiles_geom g;
    rc_tiles_geom_of(&g, eye, v, width, height, size);
    /* the caller's records where they were made for this very view (never with cells) */
    const rc_tiles_ball *pre = t->pre && t->pre_geom && !t->cells && rc_tiles_geom_fits(&g) &&
                                       memcmp(t->pre_geom, &g, sizeof g) == 0
                                   ? t->pre
                                   : NULL;

    /* two shares of the sort's order when it pays */
    int two = m >= RC_TILES_PAR_MIN;
    uint32_t half = two ? m / 2 : m;
    bin_job jobs[2];
    for (int q = 0; q < 2; q++)
        jobs[q] = (bin_job){.t = t,
                            .nodes = nodes,
                            .ball = ball,
                            .order = order,
                            .g = &g,
                            .pre = pre,
                            .base = {v->dx[0], v->dx[1], v->dx[2], v->dy[0], v->dy[1], v->dy[2],
                                     v->d0[0], v->d0[1], v->d0[2]},
                            .q = q,
                            .exit_keys = exit_keys,
                            .k0 = q ? half : 0,
                            .k1 = q ? m : half,
                            .cnt = t->fill + q * ntile};
    t->cellm_len[0] = t->cellm_len[1] = 0;
    run_two(bin_count, jobs, two);
    t->masks = t->cells && !jobs[0].wide && !jobs[1].wide;

    /* the suffix minimum of the entry keys (the exit keys' prefix maximum is taken per tile,
     * after the fill) */
    /* (the running value kept in a register: read back from memory, each step waited for
     * the store before it) */
    float *kin = t->kin, run = m ? kin[m - 1] : 0.0f;
    for (uint32_t k = m; k-- > 1;)
        kin[k - 1] = run = kin[k - 1] < run ? kin[k - 1] : run;

    /* offsets (exclusive prefix sum), the non-empty tiles, and each share's cursors: the
     * first share's entries of a tile before the second's, so the tile keeps the order */
    size_t total = 0;
    uint32_t *c0 = jobs[0].cnt, *c1 = jobs[1].cnt;
    grow((void **)&t->list, &t->list_cap, ntile, sizeof *t->list);
    t->nonempty = 0;
    for (size_t j = 0; j < ntile; j++) {
        size_t n0 = c0[j], n1 = two ? c1[j] : 0;
        t->off[j] = (uint32_t)total;
        if (n0 + n1)
            t->list[t->nonempty++] = (uint32_t)j;
        c0[j] = (uint32_t)total;
        c1[j] = (uint32_t)(total + n0);
        total += n0 + n1;
        BC_ASSERT(total < 0xFFFFFFFFu);
    }
    t->off[ntile] = (uint32_t)total;
    t->entries = (uint32_t)total;
    t->dst = room ? room(ctx, total) : NULL;
    if (!t->dst) {
        grow((void **)&t->entry, &t->entry_cap, 2 * total + 2, sizeof *t->entry);
        t->dst = t->entry;
    }
    if (exit_keys)
        grow((void **)&t->exit_key, &t->exit_cap, total + 1, sizeof *t->exit_key);
    run_two(bin_fill, jobs, two);
    /* Each tile's exit keys, its own balls' in the list's order, become their prefix maximum
     * over that list: the walk from the list's end needs a bound of the exit of an entry and
     * of every earlier entry of the same list, not of every ball earlier in the sort. Over
     * the whole sort (the bound before) the largest exit key anywhere on the screen in front
     * of a ball raised its bound; with kernels, whose reach differs from node to node, that
     * kept the exit walk scanning balls that end before the exit found. */
    if (exit_keys) {
        float *ek = t->exit_key;
        for (size_t j = 0; j < ntile; j++) {
            uint32_t p = t->off[j], end = t->off[j + 1];
            if (p == end)
                continue;
            float hi = ek[p];
            for (p++; p < end; p++)
                ek[p] = hi = ek[p] > hi ? ek[p] : hi;
        }
    }
}

void rc_tiles_free(rc_tiles *t)
{
    free(t->off);
    free(t->entry);
    free(t->exit_key);
    free(t->list);
    free(t->rect);
    free(t->kin);
    free(t->kout);
    free(t->fill);
    free(t->cellm[0]);
    free(t->cellm[1]);
    memset(t, 0, sizeof *t);
}
