/* test_sim_surface_tension.c: the Müller model's colour-field surface tension rounds a cube.
 *
 * A cube of fluid 0.04 m wide (about 1000 particles), no gravity, in a tank too far away to
 * touch, with a large sigma (2 N/m, so the capillary time sqrt(rho L^3 / sigma) is ~0.18 s)
 * runs 0.3 s. Tension pulls the corners in: the largest distance from the centre of mass,
 * sqrt(3) L / 2 = 0.87 L for the cube and 0.62 L for the sphere of its volume, measured every
 * 10 steps, must at some point fall at least 5 % below its start (measured: 23 %, close to
 * the sphere) and at least 10 % below the smallest of the same run without tension (which
 * stays at its start: pressure alone cannot round a cube). A sign error in the tension, a
 * zero poly6 Laplacian, or a wrong normal fails both. */
#include "check.h"
#include "test_sim_util.h"

static const char *json_fmt =
    "{\"tank\": {\"min\": [-0.1,-0.1,-0.1], \"max\": [0.14, 0.14, 0.14]},\n"
    " \"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.04, 0.04, 0.04]}}],\n"
    " \"physics\": {\"model\": \"muller\", \"gravity\": [0,0,0], \"sound_speed\": 5,\n"
    "              \"surface_tension\": %g}}\n";

static double max_radius(const sph_world *w)
{
    double c[3] = {0, 0, 0}, r = 0.0;
    for (uint32_t i = 0; i < w->n; i++)
        for (int a = 0; a < 3; a++)
            c[a] += w->x[3 * i + a] / w->n;
    for (uint32_t i = 0; i < w->n; i++) {
        double d = 0.0;
        for (int a = 0; a < 3; a++)
            d += (w->x[3 * i + a] - c[a]) * (w->x[3 * i + a] - c[a]);
        r = fmax(r, sqrt(d));
    }
    return r;
}

static double run(double sigma)
{
    char json[1024];
    snprintf(json, sizeof json, json_fmt, sigma);
    sph_world *w = sim_world_from_json(json, 1000, 1, 2, SPH_NB_GRID, NULL, NULL);
    double r0 = max_radius(w), r1 = r0;
    int ok = 1;
    while (ok && w->time < 0.3) {
        ok = sim_run(w, 10) == 0;
        r1 = fmin(r1, max_radius(w));
    }
    CHECK(ok, "sigma %g: run failed", sigma);
    printf("sigma %g N/m: %u particles, largest radius %.4f, smallest over the run %.4f m (%.1f "
           "%%), %.3f s; "
           "sphere of the same volume %.4f m\n",
           sigma, w->n, r0, r1, 100.0 * (r1 / r0 - 1.0), w->time,
           0.04 * cbrt(3.0 / (4.0 * 3.14159265)));
    sph_world_destroy(w);
    return r1 / r0;
}

int main(void)
{
    double with = run(2.0), without = run(0.0);
    printf("largest radius with tension / without: %.3f\n", with / without);
    CHECK(with <= 0.95, "with tension the corners moved only %.1f %%, expected >= 5 %% inwards",
          100.0 * (1.0 - with));
    CHECK(with / without <= 0.90, "tension made the cube only %.1f %% rounder than no tension",
          100.0 * (1.0 - with / without));
    return test_finish("test_sim_surface_tension");
}
