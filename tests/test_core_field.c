/* test_core_field: the double-precision field (field.h, field_spec.h): kernel values,
 * gradients against central differences, two nodes' closed-form values, the cell list giving
 * the full sum, the containment property {S^ >= T} ⊂ ∪ B(p_i, rho_i) on random scenes, and
 * field_spec.h's culling helpers (the Hessian range against a numerical Hessian, the sign
 * of the excess sum against S^ - T, K at the iso radius). */
#include "check.h"
#include "field.h"
#include "field_spec.h"
#include "nodeset.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double urand(void) /* [0, 1) */
{
    return check_urand(&rng);
}

static void random_scene(core_nodeset *s, int n, double spread, int vary)
{
    core_nodeset_clear(s);
    for (int i = 0; i < n; i++) {
        double R = vary ? 0.2 + 0.6 * urand() : 0.45;
        double st = vary ? 0.5 + 1.5 * urand() : 1.0;
        core_nodeset_add(s, (float)(spread * (2 * urand() - 1)),
                         (float)(spread * (2 * urand() - 1)), (float)(spread * (2 * urand() - 1)),
                         (float)R, (float)st, 0.0f);
    }
}

/* field_spec.h's helpers that culling relies on, against independent computations. */
static void check_spec_helpers(core_nodeset *s)
{
    /* Hess K at a point, by central differences of the analytic gradient: v^T H v for unit v
     * must lie in fs_kernel_hessian_range(u, u), and the range must be attained (radial and
     * a perpendicular direction), so it is neither wrong nor merely loose. */
    int hess_bad = 0, tight_bad = 0, pts = 0;
    double worst = 0.0;
    for (int q = 0; q < 2000; q++) {
        double R = 0.1 + 2.0 * urand(), st = 0.3 + 2.0 * urand();
        core_node n = {.x = (float)urand(),
                       .y = (float)urand(),
                       .z = (float)urand(),
                       .r = (float)R,
                       .s = (float)st};
        R = n.r;
        st = n.s;
        double dir[3] = {2 * urand() - 1, 2 * urand() - 1, 2 * urand() - 1};
        double dl = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        double r = R * (0.05 + 0.9 * urand());
        double x[3] = {n.x + r * dir[0] / dl, n.y + r * dir[1] / dl, n.z + r * dir[2] / dl};
        double y[3] = {x[0] - n.x, x[1] - n.y, x[2] - n.z};
        double u = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]) / (R * R);
        double H[3][3], h = 1e-5 * R;
        for (int j = 0; j < 3; j++) {
            double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]}, gp[3], gm[3];
            xp[j] += h;
            xm[j] -= h;
            core_kernel_grad(&n, xp, gp);
            core_kernel_grad(&n, xm, gm);
            for (int i = 0; i < 3; i++)
                H[i][j] = (gp[i] - gm[i]) / (2 * h);
        }
        double lo, hi;
        fs_kernel_hessian_range(u, u, st, 1.0 / (R * R), &lo, &hi);
        double scale = 4.0 * st / (R * R), tol = 1e-5 * scale;
        for (int t = 0; t < 8; t++) {
            double v[3] = {2 * urand() - 1, 2 * urand() - 1, 2 * urand() - 1};
            double vl2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2], q2 = 0.0;
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    q2 += v[i] * H[i][j] * v[j];
            q2 /= vl2;
            double out = fmax(lo - q2, q2 - hi);
            worst = fmax(worst, out / scale);
            hess_bad += out > tol;
        }
        /* radial direction y: eigenvalue 4 s (3u - 1) / R^2; a perpendicular one: -4 s (1-u)/R^2 */
        double yl = sqrt(u) * R, rad = 0.0, per = 0.0;
        double p[3] = {-y[1], y[0], 0.0};
        double pl = sqrt(p[0] * p[0] + p[1] * p[1]);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                rad += y[i] * H[i][j] * y[j] / (yl * yl);
                per += pl > 0 ? p[i] * H[i][j] * p[j] / (pl * pl) : lo;
            }
        tight_bad += fabs(rad - hi) > tol || fabs(per - lo) > tol;
        pts++;
    }
    CHECK(hess_bad == 0, "v^T Hess K v inside fs_kernel_hessian_range: %d of %d off, worst %g",
          hess_bad, pts * 8, worst);
    CHECK(tight_bad == 0, "Hessian range attained along and across x - p: %d of %d off", tight_bad,
          pts);

    /* sum fs_excess_term has the sign of S^ - T (bounded) and equals S - T (classic) */
    int sign_bad = 0, classic_bad = 0, signs = 0;
    for (int sc = 0; sc < 50; sc++) {
        int n = 2 + (int)(urand() * 20);
        random_scene(s, n, 0.3 + 0.5 * urand(), 1);
        double T = 0.05 + 0.5 * urand();
        for (int q = 0; q < 400; q++) {
            const core_node *c = &s->nodes[(int)(urand() * n)];
            double p[3] = {c->x + c->r * (2 * urand() - 1), c->y + c->r * (2 * urand() - 1),
                           c->z + c->r * (2 * urand() - 1)};
            double gb = 0.0, gc = -T, b = 0.0;
            for (uint32_t i = 0; i < s->count; i++) {
                const core_node *m = &s->nodes[i];
                double dx = p[0] - m->x, dy = p[1] - m->y, dz = p[2] - m->z;
                double k = fs_kernel((dx * dx + dy * dy + dz * dz) / ((double)m->r * m->r), m->s);
                gb += fs_excess_term(0, k, T);
                gc += fs_excess_term(1, k, T);
                b += k;
            }
            double vb = core_field_eval(s->nodes, s->count, CORE_FIELD_BOUNDED, p, NULL) - T;
            double vc = core_field_eval(s->nodes, s->count, CORE_FIELD_CLASSIC, p, NULL) - T;
            classic_bad += fabs(gc - vc) > 1e-12 * (1 + fabs(vc));
            if (b > 0 && fabs(vb) > 1e-9) {
                signs++;
                sign_bad += (gb > 0) != (vb > 0);
            }
        }
    }
    CHECK(sign_bad == 0, "sign of sum K(K - T) = sign of S^ - T: %d of %d off", sign_bad, signs);
    CHECK(classic_bad == 0, "classic excess sum = S - T: %d off", classic_bad);

    /* K at the iso radius is T */
    int iso_bad = 0;
    for (int q = 0; q < 1000; q++) {
        double R = 1e-3 + 10 * urand(), st = 0.1 + 3 * urand(), T = st * (0.01 + 0.98 * urand());
        double rho = fs_iso_radius(R, st, T);
        iso_bad += fabs(fs_kernel(rho * rho / (R * R), st) - T) > 1e-12 * st;
    }
    CHECK(iso_bad == 0, "K(rho) = T: %d of 1000 off", iso_bad);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--help") == 0) {
        printf("usage: test_core_field\n");
        return 0;
    }
    /* kernel */
    CHECK_NEAR(core_kernel(0.0, 2.0, 1.5), 1.5, 0.0);
    CHECK_NEAR(core_kernel(1.0, 2.0, 1.0), 0.5625, 1e-15); /* (1 - 1/4)^2 */
    CHECK_NEAR(core_kernel(4.0, 2.0, 1.0), 0.0, 0.0);
    CHECK_NEAR(core_kernel(5.0, 2.0, 1.0), 0.0, 0.0);
    CHECK_NEAR(core_iso_radius(1.0, 1.0, 0.25), sqrt(0.5), 1e-15);
    CHECK_NEAR(core_iso_radius(1.0, 1.0, 1.0), 0.0, 0.0);

    /* two nodes on the x axis at -a and +a, R = 1, s = 1: closed forms on the axis and on the
     * perpendicular bisector */
    core_nodeset *s = core_nodeset_create();
    double a = 0.25; /* exact in float, as the nodes store it */
    core_nodeset_add(s, (float)-a, 0, 0, 1.0f, 1.0f, 0);
    core_nodeset_add(s, (float)a, 0, 0, 1.0f, 1.0f, 0);
    for (double x = -1.4; x <= 1.4; x += 0.01) {
        double k1 = fabs(x + a) < 1 ? pow(1 - (x + a) * (x + a), 2) : 0;
        double k2 = fabs(x - a) < 1 ? pow(1 - (x - a) * (x - a), 2) : 0;
        double p[3] = {x, 0, 0};
        double cl = core_field_eval(s->nodes, 2, CORE_FIELD_CLASSIC, p, NULL);
        double bo = core_field_eval(s->nodes, 2, CORE_FIELD_BOUNDED, p, NULL);
        CHECK_NEAR(cl, k1 + k2, 1e-14);
        CHECK_NEAR(bo, k1 + k2 > 0 ? (k1 * k1 + k2 * k2) / (k1 + k2) : 0.0, 1e-14);
    }
    for (double y = 0; y < 1.0; y += 0.05) {
        /* on the bisector K1 = K2 = k: bounded S^ = k (a lone node's value), classic 2k */
        double k = pow(1 - (a * a + y * y), 2);
        double p[3] = {0, y, 0};
        CHECK_NEAR(core_field_eval(s->nodes, 2, CORE_FIELD_BOUNDED, p, NULL), k, 1e-14);
        CHECK_NEAR(core_field_eval(s->nodes, 2, CORE_FIELD_CLASSIC, p, NULL), 2 * k, 1e-14);
    }

    /* gradients against central differences; the cell list against the full sum */
    int grad_bad = 0, grid_bad = 0, checked = 0;
    double worst_grad = 0, worst_grid = 0;
    for (int sc = 0; sc < 40; sc++) {
        random_scene(s, 30, 1.0, 1);
        core_grid *g = core_grid_create(s->nodes, s->count, 0.0);
        for (int q = 0; q < 500; q++) {
            double p[3] = {1.6 * (2 * urand() - 1), 1.6 * (2 * urand() - 1),
                           1.6 * (2 * urand() - 1)};
            for (int kind = 0; kind < 2; kind++) {
                double gr[3], gg[3];
                double v = core_field_eval(s->nodes, s->count, (core_field)kind, p, gr);
                double vg = core_grid_eval(g, (core_field)kind, p, gg);
                double e = fabs(v - vg);
                for (int k = 0; k < 3; k++)
                    e = fmax(e, fabs(gr[k] - gg[k]));
                worst_grid = fmax(worst_grid, e);
                grid_bad += e > 1e-12;
                if (v <= 0.0)
                    continue;
                const double hstep = 1e-6;
                for (int k = 0; k < 3; k++) {
                    double pp[3] = {p[0], p[1], p[2]}, pm[3] = {p[0], p[1], p[2]};
                    pp[k] += hstep;
                    pm[k] -= hstep;
                    double fd = (core_field_eval(s->nodes, s->count, (core_field)kind, pp, NULL) -
                                 core_field_eval(s->nodes, s->count, (core_field)kind, pm, NULL)) /
                                (2 * hstep);
                    /* central difference error ~ h^2 f''' + eps/h: 1e-7 relative is ample
                     * (kernels are C1 at the support edge, so allow that region more) */
                    double err = fabs(fd - gr[k]) / (1.0 + fabs(gr[k]));
                    worst_grad = fmax(worst_grad, err);
                    grad_bad += err > 1e-5;
                    checked++;
                }
            }
        }
        core_grid_destroy(g);
    }
    CHECK(grid_bad == 0, "cell list equals the full sum: %d of %d points off, worst %g", grid_bad,
          40 * 500 * 2, worst_grid);
    CHECK(grad_bad == 0, "analytic gradient = central difference: %d of %d off, worst %g", grad_bad,
          checked, worst_grad);
    /* a grid with one node and a point far outside: zero */
    {
        core_nodeset_clear(s);
        core_nodeset_add(s, 0, 0, 0, 1, 1, 0);
        core_grid *g = core_grid_create(s->nodes, s->count, 0.0);
        double far[3] = {5, 0, 0}, gg[3];
        CHECK_NEAR(core_grid_eval(g, CORE_FIELD_CLASSIC, far, gg), 0.0, 0.0);
        double nanp[3] = {NAN, 0, 0};
        CHECK(core_grid_eval(g, CORE_FIELD_BOUNDED, nanp, NULL) == 0.0 ||
                  isnan(core_grid_eval(g, CORE_FIELD_BOUNDED, nanp, NULL)),
              "NaN point does not crash");
        core_grid_destroy(g);
    }

    /* containment: every point with S^ >= T lies inside some iso-ball. Points are drawn near
     * nodes (where S^ >= T happens); scenes vary R, s, T and density. */
    long inside_pts = 0, violations = 0, tried = 0;
    for (int sc = 0; sc < 400; sc++) {
        int n = 2 + (int)(urand() * 24);
        random_scene(s, n, 0.2 + 0.8 * urand(), 1);
        s->threshold = (float)(0.05 + 0.9 * urand() * 0.5);
        for (int q = 0; q < 3000; q++) {
            const core_node *c = &s->nodes[(int)(urand() * n)];
            double p[3] = {c->x + c->r * (2 * urand() - 1), c->y + c->r * (2 * urand() - 1),
                           c->z + c->r * (2 * urand() - 1)};
            tried++;
            double v = core_field_eval(s->nodes, s->count, CORE_FIELD_BOUNDED, p, NULL);
            if (v < s->threshold)
                continue;
            inside_pts++;
            int in = 0;
            for (uint32_t i = 0; i < s->count && !in; i++) {
                const core_node *m = &s->nodes[i];
                double rho = core_iso_radius(m->r, m->s, s->threshold);
                double dx = p[0] - m->x, dy = p[1] - m->y, dz = p[2] - m->z;
                in = dx * dx + dy * dy + dz * dz <= rho * rho;
            }
            if (!in) {
                if (violations < 5)
                    fprintf(stderr, "point (%g,%g,%g) S^=%g >= T=%g outside every iso-ball\n", p[0],
                            p[1], p[2], v, s->threshold);
                violations++;
            }
        }
    }
    printf("containment: %ld of %ld points had S^ >= T, %ld outside all iso-balls\n", inside_pts,
           tried, violations);
    CHECK(inside_pts > 100000, "enough points with S^ >= T tested: %ld", inside_pts);
    CHECK(violations == 0, "containment holds: %ld violations", violations);
    check_spec_helpers(s);
    core_nodeset_destroy(s);
    return test_finish("test_core_field");
}
