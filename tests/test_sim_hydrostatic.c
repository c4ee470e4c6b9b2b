/* test_sim_hydrostatic.c: a tank at rest holds the hydrostatic pressure profile.
 *
 * A column 0.24 m deep (10 x 24 x 10 particles) settles under gravity (with a velocity
 * relaxation that only speeds up reaching rest; the rest state does not depend on it). At
 * rest dp/dy = -rho g, and with the ideal-gas EOS the density excess at depth d is
 * rho0 g d / k, k = c^2. The sound speed is chosen low (c = 7 m/s) so that excess is about
 * 5 % at the bottom, well above the lattice's density noise. The pressure is fitted linearly
 * in depth over the interior (2 h clear of the floor, the free surface and the side walls,
 * where the kernel is cut off) and its slope must be within 5 % of rho g, rho the mean
 * density over the fitted particles; and the profile must be linear: the mean pressure of
 * every layer of height h lies within 5 % of the pressure span from the fitted line.
 *
 * With --muller the same run with Müller's (p_i + p_j) / 2 pressure form is printed for
 * reference: it reaches about twice the slope (see sph.h). The Tait EOS is compared too: at equal
 * sound speed (equal cost) the bottom density excess is printed for both. */
#include "check.h"
#include "test_sim_util.h"

static const char *scene_json =
    "{\"tank\": {\"min\": [0,0,0], \"max\": [0.1, 0.5, 0.1]},\n"
    " \"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.1, 0.24, 0.1]}}],\n"
    " \"physics\": {\"sound_speed\": 7, \"surface_tension\": 0, \"restitution\": 0,\n"
    "              \"friction\": 0, \"eos\": \"ideal\"}}\n";

typedef struct setup {
    sph_pressure_form form;
    sph_eos eos;
} setup;

static void tweak(sph_world_def *def, void *ctx)
{
    const setup *s = ctx;
    def->params.damping = 6.0f;
    def->params.pressure_form = s->form;
    def->params.eos = s->eos;
}

/* Settles and fits; returns slope / (rho g) and stores the bottom density excess. */
static double settle_and_fit(setup s, double *excess_bottom, double *residual, int *ok)
{
    sph_world *w = sim_world_from_json(scene_json, 2400, 1, 2, SPH_NB_GRID, tweak, &s);
    *ok = 1;
    double t_end = 1.0;
    while (w->time < t_end)
        if (sim_run(w, 1)) {
            *ok = 0;
            sph_world_destroy(w);
            return 0.0;
        }
    sph_world_update_density(w);
    const float h = w->params.h, g = 9.81f;
    float top = 0.0f;
    for (uint32_t i = 0; i < w->n; i++)
        top = fmaxf(top, w->x[3 * i + 1]);
    double sy = 0, sp = 0, syy = 0, syp = 0, srho = 0, bottom_rho = 0;
    int cnt = 0, nb = 0;
    for (uint32_t i = 0; i < w->n; i++) {
        const float *x = w->x + 3 * i;
        if (x[0] < h || x[0] > 0.1f - h || x[2] < h || x[2] > 0.1f - h)
            continue;
        if (x[1] < 2 * h + 0.5f * w->params.spacing && x[1] > h) {
            bottom_rho += w->rho[i];
            nb++;
        }
        if (x[1] < 2 * h || x[1] > top - 2 * h)
            continue;
        double y = x[1], p = w->p[i];
        sy += y, sp += p, syy += y * y, syp += y * p, srho += w->rho[i];
        cnt++;
    }
    double slope = (cnt * syp - sy * sp) / (cnt * syy - sy * sy);
    double rho = srho / cnt;
    /* Linear in depth: particle pressures scatter (density noise of a few 0.1 %), so compare
     * layer means: bins of height h, the mean pressure of each against the fitted line at
     * the bin's mean height, the worst deviation relative to the pressure span. */
    double icpt = (sp - slope * sy) / cnt, bin_y[16] = {0}, bin_p[16] = {0};
    int bin_n[16] = {0};
    for (uint32_t i = 0; i < w->n; i++) {
        const float *x = w->x + 3 * i;
        if (x[0] < h || x[0] > 0.1f - h || x[2] < h || x[2] > 0.1f - h || x[1] < 2 * h ||
            x[1] > top - 2 * h)
            continue;
        int b = (int)((x[1] - 2 * h) / h);
        if (b < 0 || b > 15)
            continue;
        bin_y[b] += x[1], bin_p[b] += w->p[i], bin_n[b]++;
    }
    double worst = 0.0, span = fabs(slope) * (top - 4 * h);
    for (int b = 0; b < 16; b++) {
        if (bin_n[b] < 20)
            continue;
        double y = bin_y[b] / bin_n[b], pm = bin_p[b] / bin_n[b];
        worst = fmax(worst, fabs(pm - (icpt + slope * y)) / span);
    }
    *residual = worst;
    *excess_bottom = (nb ? bottom_rho / nb : 0) / w->params.rest_density - 1.0;
    printf("  %d particles fitted, mean rho %.2f, dp/dy %.1f Pa/m, -rho g %.1f, ke %.3g J; "
           "worst layer-mean deviation %.4f of the span\n",
           cnt, rho, slope, -rho * g, sph_world_kinetic_energy(w), *residual);
    sph_world_destroy(w);
    return -slope / (rho * g);
}

int main(int argc, char **argv)
{
    int ok;
    double ex_ideal, ex_tait, ex_m, res;
    printf("Monaghan form, ideal EOS:\n");
    double r = settle_and_fit((setup){SPH_PRESSURE_MONAGHAN, SPH_EOS_IDEAL}, &ex_ideal, &res, &ok);
    CHECK(ok, "the hydrostatic run blew up");
    CHECK_NEAR(r, 1.0, 0.05);
    CHECK(res < 0.05, "profile not linear: a layer deviates by %.4f of the span (expected < 0.05)",
          res);
    printf("  slope / (rho g) = %.4f; density excess 2h above the floor %.4f\n", r, ex_ideal);

    if (argc > 1 && !strcmp(argv[1], "--muller")) {
        printf("Müller's (p_i + p_j)/2 form, ideal EOS (reference, not asserted):\n");
        double rm = settle_and_fit((setup){SPH_PRESSURE_MULLER, SPH_EOS_IDEAL}, &ex_m, &res, &ok);
        printf("  slope / (rho g) = %.4f; density excess %.4f\n", rm, ex_m);
    }

    printf("Monaghan form, Tait EOS at the same sound speed:\n");
    double rt = settle_and_fit((setup){SPH_PRESSURE_MONAGHAN, SPH_EOS_TAIT}, &ex_tait, &res, &ok);
    CHECK(ok, "the Tait hydrostatic run blew up");
    CHECK_NEAR(rt, 1.0, 0.05);
    CHECK(res < 0.05, "profile not linear: a layer deviates by %.4f of the span (expected < 0.05)",
          res);
    printf("  slope / (rho g) = %.4f; density excess %.4f (ideal: %.4f)\n", rt, ex_tait, ex_ideal);
    return test_finish("test_sim_hydrostatic");
}
