/* timestep.c: the CFL bound on the time step of weakly compressible SPH.
 *
 * Three limits, the usual ones (Monaghan 1992; Becker & Teschner 2007):
 *   sound      dt <= C_s h / (c + v_max)      a pressure wave crosses less than C_s h
 *   force      dt <= C_f sqrt(h / a_max)      a particle accelerates over less than C_f h
 *   viscosity  dt <= C_v h^2 / nu, nu = mu / rho0   explicit diffusion stays stable
 * with C_s = 0.4, C_f = 0.25, C_v = 0.125 by default. The user cap dt_max applies on top; a
 * cap above the bound does not raise it (the step is clamped, the world counts it). */
#include "sph.h"

#include <math.h>

float sph_dt_cfl(const sph_params *p, float vmax, float amax)
{
    float dt = p->cfl_sound * p->h / (p->sound_speed + vmax);
    if (amax > 0.0f) {
        float df = p->cfl_force * sqrtf(p->h / amax);
        if (df < dt)
            dt = df;
    }
    if (p->viscosity > 0.0f) {
        float dv = p->cfl_visc * p->h * p->h * p->rest_density / p->viscosity;
        if (dv < dt)
            dt = dv;
    }
    return dt;
}
