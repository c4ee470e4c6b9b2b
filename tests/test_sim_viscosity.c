/* test_sim_viscosity.c: WCSPH's optional laminar viscosity (Morris, Fox & Zhu 1997) and its
 * no-slip walls (Adami et al. 2012), one step from a set velocity field.
 *
 * A 16 s cube of fluid at rest in hydrostatic balance (s = 1 cm) in the middle of a tank three
 * times as long (no wall ahead of or behind the flow), artificial viscosity off,
 * mu = 10 Pa s (nu = 0.01 m^2/s), gravity kept so the pressure holds the column. "Interior"
 * is farther than the support h from every face of the cube, "floor row" the particles within
 * s of the floor and farther than h from the side faces.
 *  - v = (k y^2, 0, 0), k = 100 /(m s): the interior's mean a_x must be nu d2u/dy2 =
 *    2 nu k = 2 m/s^2 within 5 % (measured 1.98: the SPH Laplacian on a lattice is accurate
 *    to about 1 %). Halving the operator breaks this;
 *  - v = (1 m/s, 0, 0): a uniform flow has no shear, so the interior's |a_x| < 0.05 m/s^2
 *    (measured 0.004), while the floor row must be braked by the wall (measured -180 m/s^2,
 *    the scale is nu u / s^2 = 100): mean a_x < -1 m/s^2; with mu = 0 that row's
 *    |a_x| < 0.1 (measured 0.02), so the braking is the viscous wall term;
 *  - v = (gamma y, 0, 0), gamma = 10 /s, a Couette flow over a no-slip floor, is steady: the
 *    floor row's |a_x| must stay below 10 % of nu gamma / s = 10 m/s^2 (measured 0.15). With
 *    the wall particles at rest in the viscous term instead of at Adami's no-slip velocity it
 *    was 4.8 (tried, not committed), so this check sees the wall condition;
 *  - the artificial viscosity against walls (issue 22: the dam break's wall friction): mu = 0,
 *    alpha = 0.02, v = (1 m/s, 0, 0). The wall particles ahead of a floor particle count as
 *    approaching, so the default walls brake the floor row like a viscosity of
 *    nu_AV = alpha (h/2) c / 10 against a wall at rest: its a_x must be below
 *    -0.1 nu_AV u / s^2 (the no-slip mu term above reads 1.8 of nu u / s^2); with
 *    SPH_WALL_NO_AV (free slip) the row must feel no braking, |a_x| < 0.1 m/s^2 as with
 *    alpha = 0. This holds what docs/simulator-issue22.md's wall-friction study ran. */
#include "check.h"
#include "test_sim_util.h"

static const char *scene_json =
    "{\"tank\": {\"min\": [0,0,0], \"max\": [0.48, 0.24, 0.16]},\n"
    " \"fluid\": [{\"box\": {\"min\": [0.16,0,0], \"max\": [0.32, 0.16, 0.16]}}]}\n";

typedef struct visc_set {
    float mu, alpha;
    int wall_rules; /* -1 = the default */
} visc_set;

static void tweak(sph_world_def *def, void *ctx)
{
    const visc_set *vs = ctx;
    def->params.alpha = vs->alpha;
    def->params.viscosity = vs->mu;
    if (vs->wall_rules >= 0)
        def->params.wall_rules = vs->wall_rules;
    def->params.integrator = SPH_INTEGRATOR_EULER; /* w->a: the start's rates, as measured */
}

typedef struct accel {
    double interior, floor_row;
    int n_interior, n_floor;
    float nu_av_scale; /* alpha (h/2) c / 10 * 1 m/s / s^2, the wall AV's braking scale */
} accel;

/* One step from v = (u0 + k y^2, 0, 0); the mean x-acceleration of the interior and of the
 * row next to the floor. */
static accel one_gen(visc_set vs, float u0, float k, float gam)
{
    sph_world *w = sim_world_from_json(scene_json, 4096, 1, 2, SPH_NB_GRID, tweak, &vs);
    const float s = w->params.spacing, h = w->params.h;
    for (uint32_t i = 0; i < w->n; i++) {
        float y = w->x[3 * (size_t)i + 1];
        w->v[3 * (size_t)i] = u0 + k * y * y + gam * y;
    }
    accel r = {0};
    if (sim_run(w, 1)) {
        CHECK(0, "the step failed");
        sph_world_destroy(w);
        return r;
    }
    for (uint32_t i = 0; i < w->n; i++) {
        const float *x = w->x + 3 * (size_t)i;
        double ax = w->a[3 * (size_t)i];
        int inner = 1;
        const float lo[3] = {0.16f, 0.0f, 0.0f};
        for (int a = 0; a < 3; a++)
            inner &= x[a] > lo[a] + h && x[a] < lo[a] + 0.16f - h;
        if (inner)
            r.interior += ax, r.n_interior++;
        int side = x[0] > 0.16f + h && x[0] < 0.32f - h && x[2] > h && x[2] < 0.16f - h;
        if (side && x[1] < s)
            r.floor_row += ax, r.n_floor++;
    }
    r.nu_av_scale = w->params.alpha * 0.5f * h * w->params.sound_speed / 10.0f / (s * s);
    r.interior /= r.n_interior ? r.n_interior : 1;
    r.floor_row /= r.n_floor ? r.n_floor : 1;
    sph_world_destroy(w);
    return r;
}

static accel one(float mu, float u0, float k)
{
    return one_gen((visc_set){mu, 0.0f, -1}, u0, k, 0.0f);
}
static accel one_lin(float mu, float gam)
{
    return one_gen((visc_set){mu, 0.0f, -1}, 0.0f, 0.0f, gam);
}

int main(void)
{
    const float mu = 10.0f, k = 100.0f, nu = mu / 1000.0f;
    accel q = one(mu, 0.0f, k);
    printf("u = k y^2: interior a_x %.4f m/s^2 over %d particles, expected 2 nu k = %.4f\n",
           q.interior, q.n_interior, (double)(2.0f * nu * k));
    CHECK(q.n_interior > 100, "only %d interior particles", q.n_interior);
    CHECK(fabs(q.interior - 2.0 * nu * k) <= 0.05 * 2.0 * nu * k,
          "interior a_x %.4f, expected %.4f within 5 %%", q.interior, (double)(2.0f * nu * k));

    accel u = one(mu, 1.0f, 0.0f), f = one(0.0f, 1.0f, 0.0f);
    printf("uniform u = 1 m/s: interior a_x %.4f, floor row a_x %.4f (%d particles); without "
           "viscosity: floor row %.4f\n",
           u.interior, u.floor_row, u.n_floor, f.floor_row);
    CHECK(fabs(u.interior) < 0.02, "interior a_x %.4f in a uniform flow, expected ~0", u.interior);
    CHECK(u.n_floor > 50 && u.floor_row < -1.0,
          "floor row a_x %.4f (%d particles), expected < -1: no-slip wall braking", u.floor_row,
          u.n_floor);
    CHECK(fabs(f.floor_row) < 0.1, "floor row a_x %.4f with mu = 0, expected ~0", f.floor_row);
    const float gam = 10.0f;
    accel c = one_lin(mu, gam);
    printf("Couette u = %.0f y: interior a_x %.4f, floor row a_x %.4f (scale nu gamma / s = "
           "%.1f)\n",
           (double)gam, c.interior, c.floor_row, (double)(nu * gam / 0.01f));
    CHECK(fabs(c.floor_row) < 0.1 * nu * gam / 0.01f,
          "floor row a_x %.4f under a linear shear, expected |a_x| < %.2f: the wall is not "
          "no-slip",
          c.floor_row, 0.1 * nu * gam / 0.01);

    /* The artificial viscosity against walls: friction by default, none with SPH_WALL_NO_AV */
    const int rules = SPH_WALL_PAIR_CLAMP | SPH_WALL_ONE_SIDED | SPH_WALL_PB_CLAMP;
    accel av = one_gen((visc_set){0.0f, 0.02f, -1}, 1.0f, 0.0f, 0.0f);
    accel fs = one_gen((visc_set){0.0f, 0.02f, rules | SPH_WALL_NO_AV}, 1.0f, 0.0f, 0.0f);
    printf("uniform u = 1 m/s, alpha 0.02, mu 0: floor row a_x %.4f with the default walls "
           "(scale nu_AV u / s^2 = %.2f), %.4f with SPH_WALL_NO_AV; interior %.4f / %.4f\n",
           av.floor_row, (double)av.nu_av_scale, fs.floor_row, av.interior, fs.interior);
    CHECK(av.floor_row < -0.1 * av.nu_av_scale,
          "floor row a_x %.4f with the default walls, expected < %.3f: no wall friction from "
          "the artificial viscosity",
          av.floor_row, -0.1 * av.nu_av_scale);
    CHECK(fabs(fs.floor_row) < 0.1,
          "floor row a_x %.4f with SPH_WALL_NO_AV, expected ~0 (free slip)", fs.floor_row);
    return test_finish("test_sim_viscosity");
}
