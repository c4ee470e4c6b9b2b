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
 *
 * Pure functions of their arguments, double precision (callers that store float convert the
 * result). Written so that u >= 1 and NaN both give 0: !(u < 1) is the outside test.
 */
#ifndef BLOBCAST_FIELD_SPEC_H
#define BLOBCAST_FIELD_SPEC_H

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

#endif
