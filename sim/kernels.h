/* kernels.h: the SPH smoothing kernels, in 3D: the three of Müller, Charypar, Gross (2003)
 * for the seed's model, and Wendland's C2 (Wendland 1995; Dehnen & Aly 2012) for the default
 * weakly compressible scheme (wcsph.c).
 *
 *   poly6      W(r)      = 315/(64 pi h^9) (h^2 - r^2)^3           density, colour field
 *   spiky      grad W(r) = -45/(pi h^6) (h - r)^2 r_vec/r          pressure
 *   viscosity  lap W(r)  = 45/(pi h^6) (h - r)                     viscosity
 *
 *   wendland  W(r)      = 21/(2 pi h^3) (1 - q)^4 (1 + 4 q),  q = r/h
 *             grad W(r) = -210/(2 pi h^5) (1 - q)^3 r_vec
 *
 * Here h is always the support radius (the smoothing length of the Wendland kernel in the
 * usual notation is h/2). Every kernel is zero at and beyond r = h. The poly6 gradient and
 * Laplacian (for the colour field normal and curvature) are also here. All take the squared
 * distance where they can so the hot loops avoid a square root. The functions are inline: they sit
 * in the inner loops.
 */
#ifndef BLOBCAST_SIM_KERNELS_H
#define BLOBCAST_SIM_KERNELS_H

#include <math.h>

typedef struct sph_kernels {
    float h, h2;
    float poly6;      /* 315 / (64 pi h^9) */
    float poly6_grad; /* -6 * poly6: grad W = poly6_grad (h^2 - r^2)^2 r_vec */
    float poly6_lap;  /* -6 * poly6: lap W = poly6_lap (h^2 - r^2)(3 h^2 - 7 r^2) */
    float spiky_grad; /* -45 / (pi h^6): grad W = spiky_grad (h - r)^2 r_vec / r */
    float visc_lap;   /* 45 / (pi h^6): lap W = visc_lap (h - r) */
    float inv_h;
    float wendland;      /* 21 / (2 pi h^3) */
    float wendland_grad; /* -20 wendland / h^2: grad W = wendland_grad (1 - q)^3 r_vec */
} sph_kernels;

/* Fills k for support radius h > 0. */
void sph_kernels_init(sph_kernels *k, float h);

static inline float sph_w_poly6(const sph_kernels *k, float r2)
{
    if (r2 >= k->h2)
        return 0.0f;
    float d = k->h2 - r2;
    return k->poly6 * d * d * d;
}

/* Scalar factor g such that grad W_poly6 = g * r_vec (r_vec = x_i - x_j). */
static inline float sph_poly6_grad_factor(const sph_kernels *k, float r2)
{
    if (r2 >= k->h2)
        return 0.0f;
    float d = k->h2 - r2;
    return k->poly6_grad * d * d;
}

static inline float sph_lap_poly6(const sph_kernels *k, float r2)
{
    if (r2 >= k->h2)
        return 0.0f;
    float d = k->h2 - r2;
    return k->poly6_lap * d * (3.0f * k->h2 - 7.0f * r2);
}

/* Scalar factor g such that grad W_spiky = g * r_vec, for 0 < r < h (0 otherwise: the
 * gradient's direction is undefined at r = 0, and coincident particles get no force from it). */
static inline float sph_spiky_grad_factor(const sph_kernels *k, float r)
{
    if (r >= k->h || r <= 0.0f)
        return 0.0f;
    float d = k->h - r;
    return k->spiky_grad * d * d / r;
}

static inline float sph_lap_visc(const sph_kernels *k, float r)
{
    if (r >= k->h)
        return 0.0f;
    return k->visc_lap * (k->h - r);
}

static inline float sph_w_wendland(const sph_kernels *k, float r)
{
    if (r >= k->h)
        return 0.0f;
    float q = r * k->inv_h, u = 1.0f - q;
    return k->wendland * u * u * u * u * (1.0f + 4.0f * q);
}

/* Scalar factor g such that grad W_wendland = g * r_vec. Smooth through r = 0, where the
 * gradient vanishes (so a pair's mutual force grows linearly with its distance). */
static inline float sph_wendland_grad_factor(const sph_kernels *k, float r)
{
    if (r >= k->h)
        return 0.0f;
    float u = 1.0f - r * k->inv_h;
    return k->wendland_grad * u * u * u;
}

#endif
