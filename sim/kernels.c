/* kernels.c: normalisation constants of the 3D Müller 2003 kernels (formulas in kernels.h).
 *
 * poly6 integrates to 1 over the ball of radius h: 4 pi C int_0^h (h^2-r^2)^3 r^2 dr
 * = 4 pi C h^9 (16/315) = 1 gives C = 315/(64 pi h^9). The spiky kernel 15/(pi h^6)(h-r)^3
 * has gradient magnitude 45/(pi h^6)(h-r)^2; the viscosity kernel's Laplacian is
 * 45/(pi h^6)(h-r). Wendland C2, (1-q)^4 (1+4q) with q = r/h: 4 pi C h^3 int_0^1 (1-q)^4
 * (1+4q) q^2 dq = 4 pi C h^3 / 42 = 1 gives C = 21/(2 pi h^3); its derivative is
 * -20 C q (1-q)^3 / h. tests/test_sim_kernels.c checks the integrals and every gradient and
 * Laplacian against finite differences. */
#include "kernels.h"

void sph_kernels_init(sph_kernels *k, float h)
{
    const double pi = 3.14159265358979323846;
    double hd = h;
    double h6 = hd * hd * hd * hd * hd * hd;
    double h9 = h6 * hd * hd * hd;
    k->h = h;
    k->h2 = h * h;
    k->poly6 = (float)(315.0 / (64.0 * pi * h9));
    k->poly6_grad = (float)(-6.0 * 315.0 / (64.0 * pi * h9));
    k->poly6_lap = (float)(-6.0 * 315.0 / (64.0 * pi * h9));
    k->spiky_grad = (float)(-45.0 / (pi * h6));
    k->visc_lap = (float)(45.0 / (pi * h6));
    k->inv_h = (float)(1.0 / hd);
    k->wendland = (float)(21.0 / (2.0 * pi * hd * hd * hd));
    k->wendland_grad = (float)(-20.0 * 21.0 / (2.0 * pi * hd * hd * hd * hd * hd));
}
