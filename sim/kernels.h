/* kernels.h: the three SPH smoothing kernels of Müller, Charypar, Gross (2003), in 3D.
 *
 *   poly6      W(r)      = 315/(64 pi h^9) (h^2 - r^2)^3           density, colour field
 *   spiky      grad W(r) = -45/(pi h^6) (h - r)^2 r_vec/r          pressure
 *   viscosity  lap W(r)  = 45/(pi h^6) (h - r)                     viscosity
 *
 * Every kernel is zero at and beyond r = h. The poly6 gradient and Laplacian (for the colour
 * field normal and curvature) are also here. All take the squared distance where they can so
 * the hot loops avoid a square root. The functions are inline: they sit in the inner loops.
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

#endif
