/* test_sim_coefficients.c: the WCSPH model's two dissipative terms against their continuum
 * limits, each measured on one step of a cube of fluid with no gravity, in a tank far too
 * large to be touched, on the interior particles (more than h from the cube's faces). Both
 * checks are of the coefficient itself, so a factor 2 or a sign in either term fails here
 * (seen on deliberately broken builds: docs/simulator.md, "Tests").
 *
 *  - delta-SPH (Molteni & Colagrossi 2009): with v = 0 and rho = rho0 (1 + eps sin k x), the
 *    continuity term vanishes and the diffusion gives drho/dt = delta (h/2) c lap rho =
 *    -delta (h/2) c k^2 rho0 eps sin k x. The rate's projection on sin k x must be within 15 %
 *    of that (the SPH Laplacian of a sine with k h = 1 is a few % low).
 *  - Artificial viscosity (Monaghan 1992): with rho = rho0 and the shear v_x = U sin k y
 *    (divergence-free, so no pressure arises), the acceleration is a_x = -nu k^2 U sin k y
 *    with the viscosity of Monaghan's term acting on approaching pairs only, nu = alpha (h/2)
 *    c / 20 (half the alpha (h/2) c / 10 of the term acting on every pair, since a shear
 *    brings half of the pairs closer; exactly half only for a linear shear). Measured: 0.86 of
 *    that at k h = 1.0 and 0.87 at k h = 0.68 (a 24^3 cube), so the projection must lie in
 *    [0.75, 1.05] of it, with the default alpha: half the viscosity reads 0.43, a flipped sign
 *    -0.86. */
#include "check.h"
#include "test_sim_util.h"

#include <math.h>

static const char *cube_json =
    "{\"tank\": {\"min\": [-0.1,-0.1,-0.1], \"max\": [0.26,0.26,0.26]},\n"
    " \"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.16, 0.16, 0.16]}}],\n"
    " \"physics\": {\"gravity\": [0,0,0], \"sound_speed\": 10}}\n";

static const float L = 0.16f, EPS = 1e-3f, U = 0.05f;
static float *init_rho, *init_v;

static float wavenumber(void)
{
    return 2.0f * 3.14159265f / L;
}

static void density_wave(sph_world_def *def, void *ctx)
{
    (void)ctx;
    init_rho = malloc(def->count * sizeof(float));
    for (uint32_t i = 0; i < def->count; i++)
        init_rho[i] = def->params.rest_density *
                      (1.0f + EPS * sinf(wavenumber() * def->positions[3 * (size_t)i]));
    def->densities = init_rho;
    def->params.integrator = SPH_INTEGRATOR_EULER; /* w->drho, w->a: the start's rates */
}

static void shear_wave(sph_world_def *def, void *ctx)
{
    (void)ctx;
    init_v = calloc(3 * (size_t)def->count, sizeof(float));
    for (uint32_t i = 0; i < def->count; i++)
        init_v[3 * (size_t)i] = U * sinf(wavenumber() * def->positions[3 * (size_t)i + 1]);
    def->velocities = init_v;
    def->densities = NULL;
    def->params.integrator = SPH_INTEGRATOR_EULER;
}

static int interior(const sph_world *w, const float *x0, uint32_t i)
{
    for (int a = 0; a < 3; a++)
        if (x0[3 * (size_t)i + a] < w->params.h || x0[3 * (size_t)i + a] > L - w->params.h)
            return 0;
    return 1;
}

int main(void)
{
    sph_world *w = sim_world_from_json(cube_json, 4096, 1, 2, SPH_NB_GRID, density_wave, NULL);
    float *x0 = malloc(3 * (size_t)w->n * sizeof(float));
    memcpy(x0, w->x, 3 * (size_t)w->n * sizeof(float));
    CHECK(sim_run(w, 1) == 0, "density wave step");
    const float k = wavenumber(), hs = 0.5f * w->params.h, c = w->params.sound_speed;
    double num = 0.0, den = 0.0;
    uint32_t m = 0;
    for (uint32_t i = 0; i < w->n; i++) {
        if (!interior(w, x0, i))
            continue;
        double sn = sin((double)k * x0[3 * (size_t)i]);
        num += w->drho[i] * sn, den += sn * sn, m++;
    }
    double want = -(double)w->params.delta * hs * c * k * k * w->params.rest_density * EPS;
    double got = num / den;
    printf("delta-SPH: drho/dt of rho0 (1 + %g sin kx), k h = %.2f, %u interior particles: "
           "amplitude %.5g kg/m^3/s, continuum delta (h/2) c k^2 rho0 eps = %.5g (ratio %.3f)\n",
           (double)EPS, (double)(k * w->params.h), m, got, want, got / want);
    CHECK(got / want > 0.85 && got / want < 1.15,
          "delta-SPH rate: expected %.5g within 15 %%, got %.5g (ratio %.3f)", want, got,
          got / want);
    sph_world_destroy(w);
    free(init_rho);

    w = sim_world_from_json(cube_json, 4096, 1, 2, SPH_NB_GRID, shear_wave, NULL);
    memcpy(x0, w->x, 3 * (size_t)w->n * sizeof(float));
    CHECK(sim_run(w, 1) == 0, "shear wave step");
    num = den = 0.0, m = 0;
    for (uint32_t i = 0; i < w->n; i++) {
        if (!interior(w, x0, i))
            continue;
        double sn = sin((double)k * x0[3 * (size_t)i + 1]);
        num += w->a[3 * (size_t)i] * sn, den += sn * sn, m++;
    }
    double nu = (double)w->params.alpha * hs * c / 20.0;
    want = -nu * k * k * U;
    got = num / den;
    printf("artificial viscosity: a_x of v_x = %g sin ky, alpha %g, %u interior particles: "
           "amplitude %.5g m/s^2, continuum -nu k^2 U with nu = alpha (h/2) c / 20 = %.4g m^2/s: "
           "%.5g (ratio %.3f)\n",
           (double)U, (double)w->params.alpha, m, got, nu, want, got / want);
    CHECK(got / want > 0.75 && got / want < 1.05,
          "artificial viscosity: expected [0.75, 1.05] of %.5g, got %.5g (ratio %.3f)", want, got,
          got / want);
    sph_world_destroy(w);
    free(init_v);
    free(x0);
    return test_finish("test_sim_coefficients");
}
