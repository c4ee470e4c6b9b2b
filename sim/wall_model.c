/* wall_model.c: an opt-in wall model for WCSPH (params.wall_nu; 0, the default, never reaches
 * this file).
 *
 * Why. A wall's viscous stress lives in a boundary layer far thinner than a particle spacing:
 * a flow started at t = 0 grows a laminar layer about sqrt(pi nu t) thick, about 1 mm after
 * 0.3 s in water, against spacings of 10-25 mm here. Morris' viscous term with Adami's no-slip
 * wall velocity spreads the wall's shear over a spacing, so it carries mu u / s, a tenth of the
 * real stress or less (docs/simulator-issue22-walls.md), and the artificial viscosity against
 * wall particles is a friction set by alpha c h, not by water. Grid codes in the same position
 * give the first cell the stress of the unresolved layer beneath it (a wall function); this is
 * that for the laminar case.
 *
 * The stress. Stokes' first problem: a fluid set moving at u past a wall at rest (or a wall
 * set moving under a fluid at rest) feels tau = rho u sqrt(nu / (pi t')) after a time t'. For a
 * flow along a wall the Lagrangian reading is the classical one (Blasius' layer at x is
 * Stokes' at t' = x / U): t' is how long the fluid now at the wall has been there. So each
 * fluid particle keeps w->wall_age, the time it has spent within one spacing s of a tank
 * face (the first fluid layer sits s/2 inside a face), reset to 0 when it leaves.
 *
 * The force. A first-layer particle stands for s^2 of the face and has the mass m = rho V,
 * so the stress gives it a_i = -tau s^2 / m = -u_t (s^2 / V) sqrt(nu / (pi t')), with u_t its
 * velocity along the face (the tank is at rest). Per unit of face the stress is the same at every
 * spacing; a thin layer (the dam break's tongue) is braked harder than a deep one, as in a real
 * flow (the tip of a dam-break wave is where the bed's resistance acts most, Whitham 1955). Over
 * the step that led here (ctx->dt, the age going from t0 to t1 = t0 + dt) the stress is averaged
 * exactly: mean of t'^(-1/2) = 2 (sqrt t1 - sqrt t0) / dt, so the first contact's singular start is
 * integrated, not sampled. A particle within s of two faces (an edge) feels both. Only the six
 * faces of the tank count: obstacles (SPHERIC Test 2's box) keep the run's own wall terms.
 *
 * Use it with free-slip walls (SPH_WALL_NO_AV): it stands for the friction that the walls'
 * artificial viscosity otherwise makes up. Each thread writes only its own particles. */
#include "sph_internal.h"

#include <math.h>

void sph_wcsph_wall_model(void *vctx, int t, int nthreads)
{
    sph_step_ctx *ctx = vctx;
    sph_world *w = ctx->w;
    sph_thread_out *o = &ctx->out[t];
    const float s = w->params.spacing, dt = ctx->dt;
    const double k = sqrt((double)w->params.wall_nu / M_PI);
    const float *lo_f = w->tank.min, *hi_f = w->tank.max;
    unsigned lo, hi;
    sph_pool_range(w->n, t, nthreads, &lo, &hi);
    float amax2 = o->amax2;
    for (unsigned i = lo; i < hi; i++) {
        const float *xi = w->x + 3 * (size_t)i, *vi = w->v + 3 * (size_t)i;
        int near[3] = {0, 0, 0};
        for (int a = 0; a < 3; a++)
            near[a] = xi[a] - lo_f[a] < s || hi_f[a] - xi[a] < s;
        float t0 = w->wall_age[i];
        if (!(near[0] || near[1] || near[2])) {
            w->wall_age[i] = 0.0f;
            continue;
        }
        float t1 = t0 + dt;
        w->wall_age[i] = t1;
        if (!(dt > 0.0f))
            continue;
        /* the step's mean of sqrt(nu / (pi t')) times s^2 / V */
        double f = k * 2.0 * (sqrt((double)t1) - sqrt((double)t0)) / dt * s * s * w->rho[i] /
                   w->params.mass;
        float *ai = w->a + 3 * (size_t)i;
        for (int a = 0; a < 3; a++) {
            if (!near[a])
                continue;
            /* the velocity along the faces normal to axis a */
            for (int b = 0; b < 3; b++)
                if (b != a)
                    ai[b] -= (float)(f * vi[b]);
        }
        float a2 = ai[0] * ai[0] + ai[1] * ai[1] + ai[2] * ai[2];
        if (a2 > amax2)
            amax2 = a2;
    }
    o->amax2 = amax2;
}
