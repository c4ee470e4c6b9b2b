/* test_sim_integrator.c: the order of WCSPH's two time integrations (sph_step.c).
 *
 * A cube of fluid with no gravity, no artificial viscosity and no density diffusion, in a tank
 * it cannot reach, starts at rest with the density wave rho0 (1 + 1e-3 sin k x): a sound wave
 * that sloshes across it. The semi-discrete scheme (continuity and Monaghan's symmetric
 * pressure term with the same kernel gradient) conserves kinetic + elastic energy exactly, so
 * the energy's change over a fixed time is the time integration's error alone. It is run
 * with the step fixed at dt and dt / 2 (dt_max, below the CFL bound): the error of a p-th
 * order method falls by 2^p. Symplectic Euler must show about 2 (first order); the
 * kick-drift-kick leapfrog at least 3 (second order) and a smaller error than Euler's at the
 * same step. */
#include "check.h"
#include "test_sim_util.h"

#include <math.h>

static const char *cube_json =
    "{\"tank\": {\"min\": [-0.1,-0.1,-0.1], \"max\": [0.26,0.26,0.26]},\n"
    " \"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.16, 0.16, 0.16]}}],\n"
    " \"physics\": {\"gravity\": [0,0,0], \"sound_speed\": 10}}\n";

typedef struct run_cfg {
    sph_integrator integrator;
    float dt;
} run_cfg;

static float *init_rho;

static void setup(sph_world_def *def, void *ctx)
{
    const run_cfg *c = ctx;
    free(init_rho);
    init_rho = malloc(def->count * sizeof(float));
    for (uint32_t i = 0; i < def->count; i++)
        init_rho[i] = def->params.rest_density *
                      (1.0f + 1e-3f * sinf(2.0f * 3.14159265f / 0.16f * def->positions[3 * i]));
    def->densities = init_rho;
    def->params.integrator = c->integrator;
    def->params.dt_max = c->dt;
    def->params.alpha = 0.0f;
    def->params.delta = 0.0f;
}

/* |E(T) - E(0)| / E_elastic(0) for one integrator and step. */
static double energy_error(sph_integrator integ, float dt, double T)
{
    run_cfg c = {integ, dt};
    sph_world *w = sim_world_from_json(cube_json, 4096, 1, 2, SPH_NB_GRID, setup, &c);
    double e0 = sph_world_energy(w), el0 = sph_world_elastic_energy(w);
    int steps = (int)lround(T / dt);
    CHECK(sim_run(w, steps) == 0, "%s run", sph_integrator_name(integ));
    CHECK(w->last_dt == dt, "%s: the step %g is not the fixed %g (CFL bound %g)",
          sph_integrator_name(integ), (double)w->last_dt, (double)dt, (double)w->last_dt_cfl);
    double err = fabs(sph_world_energy(w) - e0) / el0;
    sph_world_destroy(w);
    return err;
}

int main(void)
{
    const double T = 0.008; /* half a sound crossing of the cube */
    const float dt = 2e-4f; /* the CFL bound is 3.9e-4 s */
    double eu1 = energy_error(SPH_INTEGRATOR_EULER, dt, T);
    double eu2 = energy_error(SPH_INTEGRATOR_EULER, 0.5f * dt, T);
    double kd1 = energy_error(SPH_INTEGRATOR_KDK, dt, T);
    double kd2 = energy_error(SPH_INTEGRATOR_KDK, 0.5f * dt, T);
    printf("energy error over %g s / initial elastic energy: euler %.3g (dt %g) %.3g (dt/2), "
           "ratio %.2f; kdk %.3g %.3g, ratio %.2f\n",
           T, eu1, (double)dt, eu2, eu1 / eu2, kd1, kd2, kd1 / kd2);
    CHECK(eu1 / eu2 > 1.6 && eu1 / eu2 < 2.6, "euler: expected first order (ratio ~2), got %.2f",
          eu1 / eu2);
    CHECK(kd1 / kd2 > 3.0, "kdk: expected second order (ratio ~4), got %.2f", kd1 / kd2);
    CHECK(kd1 < 0.5 * eu1, "kdk's error %.3g should be well below euler's %.3g at dt %g", kd1, eu1,
          (double)dt);
    free(init_rho);
    return test_finish("test_sim_integrator");
}
