/* field_spec.h: the one definition of the node field's math, for every C consumer.
 *
 * Everything that evaluates the surface (the CPU reference, field.c's sums, marching cubes,
 * the ambient grid, interior culling) writes the kernel, the two fields and their derivatives
 * through these functions, so a change of kernel is a change here and in the shader include
 * (shaders/), nothing else. docs/design.md section "The field" derives them.
 *
 * A node has centre p, support radius R and strength s. With u = |x - p|^2 / R^2:
 *   K(u)     = s (1 - u)^2          for u < 1, else 0
 *   dK/du    = -2 s (1 - u)         for u < 1, else 0
 *   grad K   = dK/du * 2 (x - p) / R^2
 * With B = sum K_i and A = sum K_i^2 (dA = 2 sum K_i dK_i along any direction):
 *   classic  S  = B,                 dS  = dB
 *   bounded  S^ = A / B (0 at B = 0), dS^ = (dA - S^ dB) / B
 * A lone node's iso-ball, where its own S^ = K >= T:  rho = R sqrt(1 - sqrt(T / s)).
 * An anisotropic node replaces u by |G (x - p)|^2 (the fs_aniso_ functions below); the
 * sphere is G = I/R, and everything else above keeps its form.
 *
 * Pure functions of their arguments, double precision (callers that store float convert the
 * result). Written so that u >= 1 and NaN both give 0: !(u < 1) is the outside test.
 */
#ifndef BLOBCAST_FIELD_SPEC_H
#define BLOBCAST_FIELD_SPEC_H

#include <float.h>
#include <math.h>

/* K at normalised squared distance u = r^2/R^2. */
static inline double fs_kernel(double u, double s)
{
    if (!(u < 1.0))
        return 0.0;
    double g = 1.0 - u;
    return s * g * g;
}

/* dK/du at u (0 outside the support). grad K = fs_kernel_slope * 2 (x - p) / R^2; along a ray
 * x = o + t d with |d| = 1 and tc the centre's projection, dK/dt = fs_kernel_slope *
 * 2 (t - tc) / R^2. */
static inline double fs_kernel_slope(double u, double s)
{
    if (!(u < 1.0))
        return 0.0;
    return -2.0 * s * (1.0 - u);
}

/* The range [*lo, *hi] of the eigenvalues of Hess K over points whose u lies in [umin, umax]
 * (umin < 1, umax <= 1): Hess K = -4 s / R^2 ((1 - u) I - 2 (x - p)(x - p)^T / R^2), whose
 * eigenvalues are -4 s (1 - u) / R^2 (twice, across) and 4 s (3u - 1) / R^2 (along x - p). */
static inline void fs_kernel_hessian_range(double umin, double umax, double s, double ir2,
                                           double *lo, double *hi)
{
    *lo = -4.0 * s * (1.0 - umin) * ir2;
    *hi = 4.0 * s * (3.0 * umax - 1.0) * ir2;
}

/* The bounded field S^ = A / B from the sums B = sum K and A = sum K^2; 0 where B = 0. */
static inline double fs_bounded(double a, double b)
{
    return b > 0.0 ? a / b : 0.0;
}

/* The field from the sums: classic B, bounded A / B. */
static inline double fs_value(int classic, double a, double b)
{
    return classic ? b : fs_bounded(a, b);
}

/* A derivative of the field (along one direction, or one gradient component) from the sums
 * and their derivatives da = d(sum K^2) = 2 sum K dK and db = d(sum K); 0 for the bounded
 * field where B = 0. Near the edge of the supports B is tiny but the quotient stays bounded
 * (each |2 K_i - S^| <= 2 B), so B = 0 is the only special case. */
static inline double fs_slope(int classic, double a, double b, double da, double db)
{
    if (classic)
        return db;
    if (!(b > 0.0))
        return 0.0;
    return (da - a / b * db) / b;
}

/* One node's share of g = B (S^ - T) = sum K_i (K_i - T), whose sign is that of S^ - T where
 * B > 0 (bounded); for the classic field the share of S - T = sum K_i - T is K itself. */
static inline double fs_excess_term(int classic, double k, double T)
{
    return classic ? k : k * (k - T);
}

/* Radius of a lone node's iso-ball {K >= T}: R sqrt(1 - sqrt(T/s)); R when T <= 0, 0 when
 * T >= s (the node alone never reaches T). Since S^ is a K-weighted mean of the K_i,
 * {S^ >= T} lies inside the union of these balls. */
static inline double fs_iso_radius(double R, double s, double T)
{
    if (!(T < s) || !(R > 0.0))
        return 0.0;
    if (T <= 0.0)
        return R;
    return R * sqrt(1.0 - sqrt(T / s));
}

/* ---- anisotropic kernels ----
 *
 * A node may carry a symmetric matrix G (6 floats: xx xy xz yy yz zz, units 1/m) in place of
 * its sphere: u = |G (x - p)|^2, K = fs_kernel(u, s), and the sphere of radius R is G = I/R.
 * Since G is symmetric, grad u = 2 G^T G (x - p) = 2 G (G (x - p)). Along a ray o + t d,
 * u(t) = a t^2 + b t + c with a = |G d|^2, b = 2 (G d).(G (o - p)), c = |G (o - p)|^2:
 * the same quadratic as the sphere's, with a = 1/R^2 replaced by |G d|^2. The support
 * {u < 1} is an ellipsoid inside the sphere of radius 1/sigma_min(G) (fs_aniso_reach), and
 * the iso-ellipsoid {u <= 1 - sqrt(T/s)} inside that sphere scaled by sqrt(1 - sqrt(T/s)).
 */

/* out = G v. */
static inline void fs_aniso_apply(const float g[6], const double v[3], double out[3])
{
    out[0] = (double)g[0] * v[0] + (double)g[1] * v[1] + (double)g[2] * v[2];
    out[1] = (double)g[1] * v[0] + (double)g[3] * v[1] + (double)g[4] * v[2];
    out[2] = (double)g[2] * v[0] + (double)g[4] * v[1] + (double)g[5] * v[2];
}

/* u = |G v|^2, with G v in gv. */
static inline double fs_aniso_u(const float g[6], const double v[3], double gv[3])
{
    fs_aniso_apply(g, v, gv);
    return gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2];
}

/* 1 when the symmetric m (xx xy xz yy yz zz) minus mu I is positive definite: the pivots of
 * its LDL^T factorisation are all positive (NaN fails). */
static inline int fs_sym_pd_shifted(const double m[6], double mu)
{
    double d0 = m[0] - mu;
    if (!(d0 > 0.0))
        return 0;
    double l10 = m[1] / d0, l20 = m[2] / d0;
    double d1 = m[3] - mu - l10 * m[1];
    if (!(d1 > 0.0))
        return 0;
    double e = m[4] - l20 * m[1];
    double d2 = m[5] - mu - l20 * m[2] - e * e / d1;
    return d2 > 0.0;
}

/* M = G G (symmetric, field_spec.h's layout) from the float matrix, in double. */
static inline void fs_aniso_gram(const float g[6], double m[6])
{
    double a[6];
    for (int k = 0; k < 6; k++)
        a[k] = g[k];
    m[0] = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    m[1] = a[0] * a[1] + a[1] * a[3] + a[2] * a[4];
    m[2] = a[0] * a[2] + a[1] * a[4] + a[2] * a[5];
    m[3] = a[1] * a[1] + a[3] * a[3] + a[4] * a[4];
    m[4] = a[1] * a[2] + a[3] * a[4] + a[4] * a[5];
    m[5] = a[2] * a[2] + a[4] * a[4] + a[5] * a[5];
}

/* The smallest and largest eigenvalue of the symmetric m, in closed form (the trigonometric
 * solution of the characteristic cubic: accurate to about sqrt(DBL_EPSILON) |m| where two
 * eigenvalues nearly coincide, far better elsewhere); *scale gets |q| + 2p, a bound of the
 * spectrum's magnitude. */
static inline void fs_sym_eig_range(const double m[6], double *lmin, double *lmax, double *scale)
{
    double q = (m[0] + m[3] + m[5]) / 3.0;
    double p1 = m[1] * m[1] + m[2] * m[2] + m[4] * m[4];
    double p2 =
        (m[0] - q) * (m[0] - q) + (m[3] - q) * (m[3] - q) + (m[5] - q) * (m[5] - q) + 2.0 * p1;
    double p = sqrt(p2 / 6.0);
    *lmin = *lmax = q;
    if (p > 0.0) {
        double b0 = (m[0] - q) / p, b1 = m[1] / p, b2 = m[2] / p, b3 = (m[3] - q) / p,
               b4 = m[4] / p, b5 = (m[5] - q) / p;
        double r =
            0.5 * (b0 * (b3 * b5 - b4 * b4) - b1 * (b1 * b5 - b4 * b2) + b2 * (b1 * b4 - b3 * b2));
        r = r < -1.0 ? -1.0 : (r > 1.0 ? 1.0 : r);
        double phi = acos(r) / 3.0;
        *lmax = q + 2.0 * p * cos(phi);
        *lmin = q + 2.0 * p * cos(phi + 2.0 * M_PI / 3.0);
    }
    *scale = fabs(q) + 2.0 * p;
}

/* Radius of the smallest centred sphere holding the support {|G v| < 1}: 1 / sigma_min(G) =
 * 1 / sqrt(lambda_min(M)), M = G^T G = G G. lambda_min is estimated in closed form (the
 * trigonometric solution of the characteristic cubic) and then certified from below: the
 * estimate less a margin is accepted only when M - mu I factorises as positive definite, so
 * the radius returned is never smaller than the true one (to the rounding of the 3x3
 * factorisation). The margin starts at sqrt(DBL_EPSILON) |M| (the closed form's worst error,
 * at nearly equal eigenvalues) and doubles until certified; a sphere G = I/R gets
 * R (1 + 7.5e-9). Returns INFINITY when G is singular or not finite (frames refuse such
 * matrices before they reach a renderer). */
static inline double fs_aniso_reach(const float g[6])
{
    double m[6], lmin, lmax, scale;
    fs_aniso_gram(g, m);
    fs_sym_eig_range(m, &lmin, &lmax, &scale);
    double delta = sqrt(DBL_EPSILON) * scale;
    for (int it = 0; it < 64 && lmin - delta > 0.0; it++, delta *= 2.0)
        if (fs_sym_pd_shifted(m, lmin - delta))
            return 1.0 / sqrt(lmin - delta);
    /* The estimate failed (not finite, or lambda_min below the margin): halve from the
     * smallest diagonal entry, an upper bound of lambda_min. */
    double mu = m[0] < m[3] ? m[0] : m[3];
    mu = m[5] < mu ? m[5] : mu;
    for (int it = 0; it < 2200 && mu > 0.0; it++, mu *= 0.5)
        if (fs_sym_pd_shifted(m, mu))
            return 1.0 / sqrt(mu);
    return INFINITY;
}

#endif
