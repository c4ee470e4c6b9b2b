/* test_sim_wall_model.c: the opt-in wall model (params.wall_nu, sim/wall_model.c): the stress
 * of the unresolved laminar layer of Stokes' first problem on the fluid next to a tank face.
 *
 * A 16 s cube of fluid (s = 1 cm) in hydrostatic balance in the middle of a tank three times as
 * long, set moving at u0 = 0.1 m/s along x, free-slip walls (SPH_WALL_NO_AV), no artificial or
 * laminar viscosity, symplectic Euler, 40 steps to t = T. The "floor row" is the particles
 * within s of the floor and farther than h from the cube's ends and the tank's z faces, so the
 * floor is the only face they touch; the "second row" lies between s and 2 s above the floor.
 * The same run is made with nu = 1e-5 m^2/s and without the model (nu = 0).
 *  - Stokes' layer: a face at rest under a flow u0 feels tau = rho u0 sqrt(nu / (pi t)), so
 *    over [0, T] a floor particle (one s^2 of the face, mass rho V) loses
 *    du = u0 (s^2 / V) 2 sqrt(nu T / pi). The floor row's mean u with the model, against the
 *    run without it, must have lost that within 10 % (a missing factor 2 of the time average
 *    reads 0.5 of it; a stress on the normal velocity reads 0).
 *  - Only the first layer: the second row's loss must stay below 10 % of the floor row's.
 *  - Only along the face: the floor row's mean v_y (the cube slumps) must move by less than
 *    10 % of its u's loss.
 * Measured: 1.010 of Stokes' loss; the second row's -0.9 % of it; v_y 5.7 % of it. */
#include "check.h"
#include "test_sim_util.h"

#include <math.h>
#include <stdlib.h>

static const char *scene_json =
    "{\"tank\": {\"min\": [0,0,0], \"max\": [0.48, 0.24, 0.16]},\n"
    " \"fluid\": [{\"box\": {\"min\": [0.16,0,0], \"max\": [0.32, 0.16, 0.16]}}]}\n";

static void tweak(sph_world_def *def, void *ctx)
{
    def->params.alpha = 0.0f;
    def->params.viscosity = 0.0f;
    def->params.wall_rules |= SPH_WALL_NO_AV;
    def->params.integrator = SPH_INTEGRATOR_EULER;
    def->params.wall_nu = *(const float *)ctx;
}

typedef struct rows {
    double floor_u, floor_v, second_u, vol_ratio; /* means; vol_ratio: s^2 / V over the floor */
    int n_floor, n_second;
    double time;
} rows;

static rows run(float nu, float u0, int steps)
{
    sph_world *w = sim_world_from_json(scene_json, 4096, 1, 2, SPH_NB_GRID, tweak, &nu);
    const float s = w->params.spacing, h = w->params.h;
    for (uint32_t i = 0; i < w->n; i++)
        w->v[3 * (size_t)i] = u0;
    rows r = {0};
    /* the rows by where the particles start, s^2 / V at the start */
    uint8_t *row = calloc(w->n, 1);
    for (uint32_t i = 0; i < w->n; i++) {
        const float *x = w->x + 3 * (size_t)i;
        int side = x[0] > 0.16f + h && x[0] < 0.32f - h && x[2] > h && x[2] < 0.16f - h;
        if (side && x[1] < s) {
            row[i] = 1;
            r.vol_ratio += (double)s * s * w->rho[i] / w->params.mass;
            r.n_floor++;
        } else if (side && x[1] < 2.0f * s) {
            row[i] = 2;
        }
    }
    if (sim_run(w, steps)) {
        CHECK(0, "the run failed");
        free(row);
        sph_world_destroy(w);
        return r;
    }
    for (uint32_t i = 0; i < w->n; i++) {
        const float *v = w->v + 3 * (size_t)i;
        if (row[i] == 1)
            r.floor_u += v[0], r.floor_v += v[1];
        else if (row[i] == 2)
            r.second_u += v[0], r.n_second++;
    }
    int nf = r.n_floor ? r.n_floor : 1, ns = r.n_second ? r.n_second : 1;
    r.floor_u /= nf, r.floor_v /= nf, r.second_u /= ns, r.vol_ratio /= nf;
    r.time = w->time;
    free(row);
    sph_world_destroy(w);
    return r;
}

int main(void)
{
    const float u0 = 0.1f, nu = 1e-5f;
    const int steps = 40;
    rows off = run(0.0f, u0, steps), on = run(nu, u0, steps);
    CHECK(on.n_floor > 50 && on.n_second > 50, "rows of %d and %d particles", on.n_floor,
          on.n_second);
    CHECK(fabs(on.time - off.time) < 1e-3 * off.time, "the runs' times differ: %.6f and %.6f s",
          on.time, off.time);
    double expected = u0 * on.vol_ratio * 2.0 * sqrt(nu * on.time / M_PI);
    double lost = off.floor_u - on.floor_u, lost2 = off.second_u - on.second_u;
    printf("T = %.5f s (%d steps), s^2 / V %.4f /m: floor row u %.6f (model) / %.6f (none), lost "
           "%.3e m/s, Stokes' layer %.3e (ratio %.3f); second row lost %.3e; floor v_y %.2e / "
           "%.2e\n",
           on.time, steps, on.vol_ratio, on.floor_u, off.floor_u, lost, expected, lost / expected,
           lost2, on.floor_v, off.floor_v);
    CHECK(fabs(lost - expected) <= 0.1 * expected,
          "the floor row lost %.3e m/s, expected %.3e within 10 %% (Stokes' first problem)", lost,
          expected);
    CHECK(fabs(lost2) <= 0.1 * fabs(lost),
          "the second row lost %.3e m/s, more than 10 %% of the floor row's %.3e", lost2, lost);
    CHECK(fabs(on.floor_v - off.floor_v) < 0.1 * fabs(lost),
          "the floor row's v_y moved by %.2e m/s, more than 10 %% of its u's %.3e: the stress is "
          "not along the face",
          on.floor_v - off.floor_v, lost);
    return test_finish("test_sim_wall_model");
}
