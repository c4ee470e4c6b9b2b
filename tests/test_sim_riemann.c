/* test_sim_riemann.c: the opt-in Riemann dissipation (params.dissipation
 * SPH_DISSIPATION_RIEMANN, wcsph.c force_cf_riemann) against the formula of Zhang, Hu & Adams
 * (2017), written out here with the paper's eta = 3, not read from the code's defaults.
 *
 * Two fluid particles a distance r apart along x, in a tank far too large to be touched, no
 * gravity, at rho0, stepped once with symplectic Euler (w->a is then the start's acceleration,
 * the forces seeing the density after one continuity update). The same pair is run with the
 * Riemann dissipation and with the artificial viscosity at alpha = 0: the pressure terms are
 * the same in both, so the difference of the accelerations is the dissipation alone,
 *   a_0 - a_0(none) = -m rho~ beta du / (rho_0 rho_1) g(r) (x_0 - x_1),
 * du = -(v_0 - v_1) . (x_0 - x_1) / r, beta = min(eta max(du, 0), c), rho~ the pair's mean.
 * Checked, each within 0.5 %: approaching below the limiter's cap (beta = eta du: a doubled
 * eta or a halved one reads 2 or 0.5), approaching above it (beta = c: a missing cap reads
 * eta du / c = 1.8), receding (0: a flipped sign of du gives a non-zero term here and 0 in the
 * first case), params.riemann_eta 1.5 in the first case (half), the same with the study
 * pressure gradient (wcsph_pgrad.c's copy of the term), and alpha 0.02 against alpha 0 with
 * the Riemann dissipation on (bit for bit: the artificial viscosity is replaced, not added).
 * Then one particle moving at a wall face: the dissipation against the wall particles (their
 * velocity 0, their mass and their Adami density) summed here the same way, and 0 with the
 * free-slip wall rule. And the scene keys (physics.dissipation, physics.riemann_eta) reach the
 * world's parameters, an unknown value or the Müller model refused. */
#include "check.h"
#include "kernels.h"
#include "test_sim_util.h"

#include <math.h>

static const char *box_json =
    "{\"tank\": {\"min\": [-0.5,-0.5,-0.5], \"max\": [0.5,0.5,0.5]},\n"
    " \"fluid\": [{\"box\": {\"min\": [-0.02,-0.02,-0.02], \"max\": [0.02,0.02,0.02]}}],\n"
    " \"physics\": {\"gravity\": [0,0,0], \"sound_speed\": 10}}\n";

static const float PAPER_ETA = 3.0f; /* Zhang, Hu & Adams 2017 */

typedef struct setup {
    float x[6], v[6];
    int riemann;
    float eta, alpha;
    int pgrad, wall_rules;
} setup;

static void two_particles(sph_world_def *def, void *ctx)
{
    const setup *s = ctx;
    def->count = 2;
    def->positions = s->x;
    def->velocities = s->v;
    def->densities = NULL;
    def->params.integrator = SPH_INTEGRATOR_EULER;
    def->params.dissipation = s->riemann ? SPH_DISSIPATION_RIEMANN : SPH_DISSIPATION_ARTIFICIAL;
    if (s->eta > 0.0f)
        def->params.riemann_eta = s->eta;
    def->params.alpha = s->alpha;
    def->params.pgrad = s->pgrad;
    if (s->wall_rules >= 0)
        def->params.wall_rules = s->wall_rules;
}

/* One step of the setup; a0 gets particle 0's acceleration, w (if wanted) the world. */
static sph_world *step_once(setup *s, float a0[3])
{
    sph_world *w = sim_world_from_json(box_json, 8, 1, 1, SPH_NB_GRID, two_particles, s);
    CHECK(w->n == 2, "two fluid particles, got %u", w->n);
    CHECK(sim_run(w, 1) == 0, "one step");
    for (int a = 0; a < 3; a++)
        a0[a] = w->a[a];
    return w;
}

/* The paper's term on particle 0 from neighbour j at x0 - xj = d, relative velocity vij. */
static double paper_term(const sph_world *w, uint32_t j, const double d[3], const double vij[3],
                         double eta, double mj)
{
    double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (r >= w->params.h)
        return 0.0;
    double du = -(vij[0] * d[0] + vij[1] * d[1] + vij[2] * d[2]) / r;
    double c = w->params.sound_speed, beta = eta * (du > 0.0 ? du : 0.0);
    beta = beta < c ? beta : c;
    double rho0 = w->rho[0], rhoj = w->rho[j];
    double g = sph_wendland_grad_factor(&w->kern, (float)r);
    return -mj * 0.5 * (rho0 + rhoj) * beta * du / (rho0 * rhoj) * g; /* times d */
}

/* The pair case: returns the measured dissipation's x component over the paper's. */
static double pair_case(const char *name, float r, float u, float eta, int pgrad, double want_eta)
{
    setup s = {.x = {-0.5f * r, 0, 0, 0.5f * r, 0, 0}, .v = {u, 0, 0, -u, 0, 0}};
    s.pgrad = pgrad, s.wall_rules = -1;
    float an[3], ar[3];
    sph_world *w = step_once(&s, an);
    sph_world_destroy(w);
    s.riemann = 1, s.eta = eta;
    w = step_once(&s, ar);
    double d[3] = {-r, 0, 0}, vij[3] = {2.0 * u, 0, 0};
    double want = paper_term(w, 1, d, vij, want_eta, w->params.mass) * d[0];
    double got = (double)ar[0] - (double)an[0];
    printf("%-34s r %.4f m (h %.4f), u %+.2f m/s: a_x %+.6g - %+.6g = %+.6g m/s^2, paper %+.6g\n",
           name, (double)r, (double)w->params.h, (double)u, (double)ar[0], (double)an[0], got,
           want);
    CHECK(fabs(ar[1] - an[1]) < 1e-6 && fabs(ar[2] - an[2]) < 1e-6, "%s: off-axis term", name);
    sph_world_destroy(w);
    if (want == 0.0) {
        CHECK(fabs(got) < 1e-6, "%s: expected no dissipation, got %g", name, got);
        return 1.0;
    }
    CHECK(fabs(got / want - 1.0) < 5e-3, "%s: expected %.6g, got %.6g (ratio %.4f)", name, want,
          got, got / want);
    return got / want;
}

/* One particle at speed u toward the tank's -x face from dist: the wall particles' term. */
static void wall_case(const char *name, int wall_rules, int expect_zero)
{
    const float u = -0.3f;
    setup s = {.x = {-0.5f + 0.01f, 0.003f, -0.002f, 0.2f, 0.2f, 0.2f}, .v = {u, 0.1f, 0}};
    s.wall_rules = wall_rules;
    float an[3], ar[3];
    sph_world *w = step_once(&s, an);
    sph_world_destroy(w);
    s.riemann = 1;
    w = step_once(&s, ar);
    double want[3] = {0, 0, 0};
    uint32_t near = 0;
    if (!expect_zero)
        for (uint32_t b = 0; b < w->nb; b++) {
            uint32_t j = w->n + b;
            double d[3], vij[3];
            for (int a = 0; a < 3; a++) {
                d[a] = (double)s.x[a] - w->x[3 * (size_t)j + a];
                vij[a] = s.v[a];
            }
            double t = paper_term(w, j, d, vij, PAPER_ETA, w->mass_b);
            near += t != 0.0;
            for (int a = 0; a < 3; a++)
                want[a] += t * d[a];
        }
    double got[3], err = 0.0, mag = 1e-12;
    for (int a = 0; a < 3; a++) {
        got[a] = (double)ar[a] - an[a];
        err += (got[a] - want[a]) * (got[a] - want[a]);
        mag += want[a] * want[a];
    }
    printf("%-34s %u dissipating wall particles: (%+.5g %+.5g %+.5g), paper (%+.5g %+.5g %+.5g) "
           "m/s^2\n",
           name, near, got[0], got[1], got[2], want[0], want[1], want[2]);
    if (expect_zero)
        CHECK(sqrt(got[0] * got[0] + got[1] * got[1] + got[2] * got[2]) < 1e-6,
              "%s: expected no wall term", name);
    else
        CHECK(near > 0 && sqrt(err / mag) < 5e-3, "%s: relative error %.4g", name, sqrt(err / mag));
    sph_world_destroy(w);
}

/* The scene keys physics.dissipation and physics.riemann_eta. */
static void scene_keys(void)
{
    static const char *json =
        "{\"tank\": {\"min\": [0,0,0], \"max\": [0.1,0.1,0.1]},\n"
        " \"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.05,0.05,0.05]}}],\n"
        " \"physics\": {\"dissipation\": \"riemann\", \"riemann_eta\": 2}}\n";
    sph_world *w = sim_world_from_json(json, 64, 1, 1, SPH_NB_GRID, NULL, NULL);
    CHECK(w->params.dissipation == SPH_DISSIPATION_RIEMANN && w->params.riemann_eta == 2.0f,
          "scene keys: dissipation %d, eta %g", (int)w->params.dissipation,
          (double)w->params.riemann_eta);
    sph_world_destroy(w);
    static const char *bad[] = {
        "{\"tank\": {\"min\": [0,0,0], \"max\": [0.1,0.1,0.1]}, \"fluid\": [{\"box\": {\"min\": "
        "[0,0,0], \"max\": [0.05,0.05,0.05]}}],"
        " \"physics\": {\"dissipation\": \"roe\"}}",
        "{\"tank\": {\"min\": [0,0,0], \"max\": [0.1,0.1,0.1]}, \"fluid\": [{\"box\": {\"min\": "
        "[0,0,0], \"max\": [0.05,0.05,0.05]}}],"
        " \"physics\": {\"model\": \"muller\", \"dissipation\": \"riemann\"}}",
    };
    for (int k = 0; k < 2; k++) {
        sph_scene sc;
        char err[512] = "";
        int rc = sph_scene_parse(&sc, bad[k], strlen(bad[k]), "bad", err, sizeof err);
        sph_world *bw = NULL;
        if (!rc) {
            sph_scene_opts o = {.particles = 64, .seed = 1, .threads = 1, .neighbors = SPH_NB_GRID};
            rc = sph_scene_world(&sc, &o, &bw, err, sizeof err);
        }
        printf("bad scene %d: %s\n", k, err);
        CHECK(rc != 0 && bw == NULL, "bad scene %d accepted", k);
        if (bw)
            sph_world_destroy(bw);
    }
}

int main(void)
{
    scene_keys();
    sph_params def;
    sph_params_default(&def, 0.01f, SPH_MODEL_WCSPH);
    CHECK(def.dissipation == SPH_DISSIPATION_ARTIFICIAL, "the default stays artificial");
    const float r = 0.012f; /* about the lattice's spacing (h = 2.6 s) */
    pair_case("approaching, beta = eta du", r, 0.2f, 0.0f, 0, PAPER_ETA);
    pair_case("approaching, beta = c (the cap)", r, 3.0f, 0.0f, 0, PAPER_ETA);
    pair_case("receding", r, -0.2f, 0.0f, 0, PAPER_ETA);
    pair_case("approaching, riemann_eta 1.5", r, 0.2f, 1.5f, 0, 1.5);
    pair_case("approaching, --pgrad diff", r, 0.2f, 0.0f, SPH_PGRAD_DIFF, PAPER_ETA);

    setup s = {.x = {-0.006f, 0, 0, 0.006f, 0, 0}, .v = {0.2f, 0, 0, -0.2f, 0, 0}};
    s.riemann = 1, s.wall_rules = -1, s.alpha = 0.02f;
    float a1[3], a2[3];
    sph_world *w = step_once(&s, a1);
    sph_world_destroy(w);
    s.alpha = 0.0f;
    w = step_once(&s, a2);
    sph_world_destroy(w);
    printf("riemann with alpha 0.02 / 0: a_x %+.8g / %+.8g\n", (double)a1[0], (double)a2[0]);
    CHECK(memcmp(a1, a2, sizeof a1) == 0, "alpha must not act with the Riemann dissipation");

    wall_case("wall, default rules", -1, 0);
    wall_case("wall, free slip",
              SPH_WALL_PAIR_CLAMP | SPH_WALL_ONE_SIDED | SPH_WALL_PB_CLAMP | SPH_WALL_NO_AV, 1);
    return test_finish("test_sim_riemann");
}
