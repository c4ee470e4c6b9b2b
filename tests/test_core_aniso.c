/* test_core_aniso: the anisotropic kernel K(|G (x - c)|) on the CPU (field_spec.h, field.c,
 * cpuref.c, mcubes.c) against independent arithmetic: fs_aniso_reach never below the true
 * 1/sigma_min and within a hair of it (needles, pancakes, equal and nearly equal axes), the
 * reach a scene keeps for its renderers (core_nodeset_reach: the same, safe after changes), the
 * sphere G = I/R equal to the isotropic kernel, values against the eigenframe, gradients
 * against central differences, the cell list equal to the full sum, containment of
 * {S^ >= T} in the iso-ellipsoids' bounding spheres, the CPU reference's depth and normal
 * on a lone rotated ellipsoid against the ray-quadric intersection, the eye inside a
 * pancake, and marching cubes' vertices on the same iso-ellipsoid. */
#include "aniso_test_util.h"
#include "camera.h"
#include "check.h"
#include "cpuref.h"
#include "field.h"
#include "field_spec.h"
#include "mcubes.h"
#include "nodeset.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng = 0xD1B54A32D192ED03ull;
static double urand(void)
{
    return check_urand(&rng);
}

/* M = G G in double from the float matrix, as a full 3x3. */
static void gram(const float g[6], double m[3][3])
{
    double a[3][3] = {{g[0], g[1], g[2]}, {g[1], g[3], g[4]}, {g[2], g[4], g[5]}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            m[i][j] = 0.0;
            for (int k = 0; k < 3; k++)
                m[i][j] += a[i][k] * a[k][j];
        }
}

static double quad_form(double m[3][3], const double u[3], const double v[3])
{
    double s = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            s += u[i] * m[i][j] * v[j];
    return s;
}

static void check_reach(void)
{
    /* spheres: R, rounded up by at most the certification margin */
    int sphere_bad = 0;
    for (int q = 0; q < 200; q++) {
        float R = (float)(0.01 + urand());
        float g[6] = {1.0f / R, 0, 0, 1.0f / R, 0, 1.0f / R};
        double r = fs_aniso_reach(g), truth = 1.0 / (double)g[0];
        sphere_bad += !(r >= truth && r <= truth * (1.0 + 1e-7));
    }
    CHECK(sphere_bad == 0, "reach of I/R in [R, R (1 + 1e-7)]: %d of 200 off", sphere_bad);
    /* rotated needles, pancakes, three axes, nearly equal axes; the truth from the float
     * matrix's own smallest eigenvalue by bisection on its positive definiteness */
    int low = 0, loose = 0, n = 0;
    double worst = 0.0;
    for (int q = 0; q < 3000; q++) {
        float g[6];
        double kappa = q % 4 == 3 ? 1.0 + 1e-9 * urand() : 1.0 + 15.0 * urand();
        aniso_random_matrix(&rng, 0.02 + urand(), kappa, q % 3, g);
        double m6[6], mm[3][3];
        gram(g, mm);
        m6[0] = mm[0][0], m6[1] = mm[0][1], m6[2] = mm[0][2], m6[3] = mm[1][1], m6[4] = mm[1][2],
        m6[5] = mm[2][2];
        double lo = 0.0, hi = mm[0][0] < mm[1][1] ? mm[0][0] : mm[1][1];
        hi = mm[2][2] < hi ? mm[2][2] : hi;
        for (int it = 0; it < 200; it++) {
            double mid = 0.5 * (lo + hi);
            if (fs_sym_pd_shifted(m6, mid))
                lo = mid;
            else
                hi = mid;
        }
        double truth = 1.0 / sqrt(hi), r = fs_aniso_reach(g);
        /* the support's farthest point along the smallest singular direction: any point with
         * |G v| < 1 has |v| < truth, so r below truth (beyond rounding) is unsafe */
        low += !(r >= truth * (1.0 - 1e-14));
        /* the certification margin is sqrt(DBL_EPSILON) |M| (doubled at most once or twice),
         * about 1e-8 kappa(G)^2 relative: 3e-6 at kappa 16 */
        loose += !(r <= truth * (1.0 + 2e-5));
        worst = fmax(worst, r / truth - 1.0);
        n++;
    }
    CHECK(low == 0, "fs_aniso_reach >= 1/sigma_min: %d of %d below", low, n);
    CHECK(loose == 0, "fs_aniso_reach within 2e-5 of 1/sigma_min: %d of %d looser, worst %g", loose,
          n, worst);
    /* a random point of the support lies in the reach sphere */
    int outside = 0;
    for (int q = 0; q < 20000; q++) {
        float g[6];
        aniso_random_matrix(&rng, 1.0, 16.0, q % 3, g);
        double v[3] = {3 * (2 * urand() - 1), 3 * (2 * urand() - 1), 3 * (2 * urand() - 1)}, gv[3];
        if (fs_aniso_u(g, v, gv) < 1.0)
            outside += sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) > fs_aniso_reach(g);
    }
    CHECK(outside == 0, "support points inside the reach sphere: %d outside", outside);
    float bad[6] = {1, 0, 0, 1, 0, 0}; /* singular */
    CHECK(isinf(fs_aniso_reach(bad)), "singular G: reach inf, got %g", fs_aniso_reach(bad));
}

/* The reach a scene keeps from core_nodeset_update_bounds: core_nodeset_reach hands on the same
 * double as fs_aniso_reach while the matrices are the ones it saw, and one never below the
 * current matrix's once they were changed in place (scaled, or swapped between nodes) without
 * a new update; a node added by hand drops the kept values. */
static void check_kept_reach(void)
{
    enum { N = 600 };
    core_nodeset *s = core_nodeset_create();
    float *g = malloc(6 * sizeof *g * N);
    for (int i = 0; i < N; i++) {
        core_nodeset_add(s, (float)urand(), (float)urand(), (float)urand(), 0.1f, 1.0f, 0.0f);
        aniso_random_matrix(&rng, 0.02 + urand(), 1.0 + 15.0 * urand(), i % 3, g + 6 * i);
    }
    aniso_scene_attach(s, g);
    CHECK(s->reach_count == N, "update_bounds keeps %u reaches, want %d", s->reach_count, N);
    int differ = 0;
    for (uint32_t i = 0; i < N; i++)
        differ += core_nodeset_reach(s, i) != fs_aniso_reach(s->aniso + 6 * (size_t)i);
    CHECK(differ == 0, "kept reach equals fs_aniso_reach: %d of %d differ", differ, N);
    /* in place, no update: a third grown (reach halves: the kept one still holds), a third
     * shrunk (reach doubles: the kept one is too small), a third swapped with a neighbour */
    for (int i = 0; i < N; i++) {
        float *m = s->aniso + 6 * (size_t)i;
        for (int k = 0; k < 6; k++)
            m[k] = i % 3 == 0 ? 2.0f * m[k] : i % 3 == 1 ? 0.5f * m[k] : g[6 * ((i + 1) % N) + k];
    }
    int low = 0, fresh = 0;
    for (uint32_t i = 0; i < N; i++) {
        double now = fs_aniso_reach(s->aniso + 6 * (size_t)i), r = core_nodeset_reach(s, i);
        low += !(r >= now);
        fresh += i % 3 == 1 && r != now;
    }
    CHECK(low == 0, "changed matrices: %d of %d reaches below the current one's", low, N);
    CHECK(fresh == 0, "shrunk matrices: %d of %d not recomputed", fresh, N / 3);
    core_nodeset_add(s, 0.0f, 0.0f, 0.0f, 0.1f, 1.0f, 0.0f);
    CHECK(s->reach_count == 0 && !s->has_aniso, "a node added by hand: %u kept", s->reach_count);
    free(g);
    core_nodeset_destroy(s);
}

static void check_values(void)
{
    /* G = I/R against the sphere kernel, value and gradient */
    int sph_bad = 0;
    for (int q = 0; q < 2000; q++) {
        float R = 0.5f;
        core_node n = {.x = 0.1f, .y = -0.2f, .z = 0.3f, .r = R, .s = 1.5f};
        float g[6] = {2.0f, 0, 0, 2.0f, 0, 2.0f};
        double x[3] = {0.1 + 1.2 * R * (2 * urand() - 1), -0.2 + 1.2 * R * (2 * urand() - 1),
                       0.3 + 1.2 * R * (2 * urand() - 1)};
        double ga[3], gi[3];
        double ka = core_kernel_grad_g(&n, g, x, ga), ki = core_kernel_grad(&n, x, gi);
        int bad = fabs(ka - ki) > 1e-14;
        for (int k = 0; k < 3; k++)
            bad |= fabs(ga[k] - gi[k]) > 1e-13;
        sph_bad += bad;
    }
    CHECK(sph_bad == 0, "G = I/R equals the sphere kernel: %d of 2000 off", sph_bad);
    /* rotated ellipsoids: value against the eigenframe, gradient against differences */
    int val_bad = 0, grad_bad = 0, pts = 0;
    double worst_g = 0.0;
    for (int q = 0; q < 400; q++) {
        double Q[9], a[3] = {0.05 + 0.5 * urand(), 0.05 + 0.5 * urand(), 0.05 + 0.5 * urand()};
        float g[6];
        aniso_random_rotation(&rng, Q);
        aniso_matrix(Q, a, g);
        core_node n = {.x = (float)urand(),
                       .y = (float)urand(),
                       .z = (float)urand(),
                       .r = 0.3f,
                       .s = (float)(0.5 + urand())};
        double mm[3][3];
        gram(g, mm);
        for (int p = 0; p < 25; p++) {
            double v[3] = {(2 * urand() - 1) * 0.6, (2 * urand() - 1) * 0.6,
                           (2 * urand() - 1) * 0.6};
            double x[3] = {n.x + v[0], n.y + v[1], n.z + v[2]}, gr[3];
            double k = core_kernel_grad_g(&n, g, x, gr);
            double u = quad_form(mm, v, v);
            double kt = u < 1.0 ? n.s * (1 - u) * (1 - u) : 0.0;
            val_bad += fabs(k - kt) > 1e-12 * n.s;
            if (!(u < 0.999 && u > 1e-3))
                continue;
            pts++;
            for (int c = 0; c < 3; c++) {
                double h = 1e-6, xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]}, dum[3];
                xp[c] += h;
                xm[c] -= h;
                double fd =
                    (core_kernel_grad_g(&n, g, xp, dum) - core_kernel_grad_g(&n, g, xm, dum)) /
                    (2 * h);
                double scale = 4.0 * n.s * 400.0; /* |grad K| <= 4 s sigma_max (<= 20 here) */
                double e = fabs(fd - gr[c]) / scale;
                worst_g = fmax(worst_g, e);
                grad_bad += e > 1e-6;
            }
        }
    }
    CHECK(val_bad == 0, "K(|G v|) = s (1 - v^T G G v)^2: %d off", val_bad);
    CHECK(pts > 400 && grad_bad == 0, "gradient = central difference: %d of %d off, worst %g",
          grad_bad, 3 * pts, worst_g);
}

static void random_aniso_scene(core_nodeset *s, int n, double spread, double kappa)
{
    core_nodeset_clear(s);
    float *g = malloc((size_t)n * 6 * sizeof *g);
    for (int i = 0; i < n; i++) {
        double R = 0.2 + 0.3 * urand();
        core_nodeset_add(s, (float)(spread * (2 * urand() - 1)),
                         (float)(spread * (2 * urand() - 1)), (float)(spread * (2 * urand() - 1)),
                         (float)R, 1.0f, 0.0f);
        aniso_random_matrix(&rng, R, 1.0 + (kappa - 1.0) * urand(), i % 3, g + 6 * i);
    }
    aniso_scene_attach(s, g);
    free(g);
}

static void check_sums(void)
{
    core_nodeset *s = core_nodeset_create();
    random_aniso_scene(s, 120, 1.0, 16.0);
    s->threshold = 0.3f;
    core_grid *grid = core_grid_create_scene(s, 0.0);
    int grid_bad = 0, viol = 0, inside = 0;
    double worst = 0.0;
    for (int q = 0; q < 20000; q++) {
        double x[3] = {2.0 * (2 * urand() - 1), 2.0 * (2 * urand() - 1), 2.0 * (2 * urand() - 1)};
        double g1[3], g2[3];
        double f1 = core_field_eval_scene(s, x, g1), f2 = core_grid_eval(grid, s->field, x, g2);
        double e = fabs(f1 - f2);
        for (int k = 0; k < 3; k++)
            e = fmax(e, 1e-2 * fabs(g1[k] - g2[k]));
        worst = fmax(worst, e);
        grid_bad += e > 1e-12;
        if (f1 >= s->threshold) {
            /* {S^ >= T} lies in the union of the iso-ellipsoids, and so of their spheres */
            inside++;
            int in_ell = 0, in_ball = 0;
            for (uint32_t i = 0; i < s->count; i++) {
                const core_node *n = &s->nodes[i];
                double v[3] = {x[0] - n->x, x[1] - n->y, x[2] - n->z}, gv[3];
                double rho = fs_iso_radius(1.0, n->s, s->threshold);
                in_ell |= fs_aniso_u(core_nodeset_matrix(s, i), v, gv) <= rho * rho;
                in_ball |=
                    sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) <= core_node_ball_radius(s, n);
            }
            viol += !(in_ell && in_ball);
        }
    }
    CHECK(grid_bad == 0, "cell list equals the full sum (aniso): %d off, worst %g", grid_bad,
          worst);
    CHECK(inside > 500 && viol == 0, "containment in the iso-ellipsoids: %d of %d outside", viol,
          inside);
    /* scene bounds hold every reach sphere */
    int bnd_bad = 0;
    for (uint32_t i = 0; i < s->count; i++) {
        const core_node *n = &s->nodes[i];
        double r = core_node_reach(n, core_nodeset_matrix(s, i)), p[3] = {n->x, n->y, n->z};
        for (int k = 0; k < 3; k++)
            bnd_bad += p[k] - r < s->bounds_min[k] || p[k] + r > s->bounds_max[k];
    }
    CHECK(bnd_bad == 0, "scene bounds hold the reach spheres: %d off", bnd_bad);
    core_grid_destroy(grid);
    core_nodeset_destroy(s);
}

/* First t >= 0 with u(t) = uT for the quadric (x - c)^T M (x - c), -1 when none. */
static double ray_quadric(double m[3][3], const double o[3], const double d[3], const double c[3],
                          double uT)
{
    double v[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
    double A = quad_form(m, d, d), B = 2.0 * quad_form(m, d, v), C = quad_form(m, v, v) - uT;
    double disc = B * B - 4 * A * C;
    if (!(disc > 0.0))
        return -1.0;
    double qq = -0.5 * (B + copysign(sqrt(disc), B));
    double t0 = qq / A, t1 = C / qq;
    double ta = fmin(t0, t1), tb = fmax(t0, t1);
    return ta >= 0.0 ? ta : (tb >= 0.0 && C > 0.0 ? tb : -1.0);
}

static void check_cpuref_lone(core_field kind, int shape)
{
    core_nodeset *s = core_nodeset_create();
    s->field = kind;
    s->threshold = 0.4f;
    double R = 0.5;
    core_nodeset_add(s, 0.25f, -0.125f, 0.5f, (float)R, 1.0f, 0);
    float g[6];
    aniso_random_matrix(&rng, R, 16.0, shape, g);
    aniso_scene_attach(s, g);
    double c[3] = {0.25, -0.125, 0.5}, mm[3][3];
    gram(g, mm);
    double rho = fs_iso_radius(1.0, 1.0, s->threshold); /* a lone node: S = S^ = K */
    double reach = fs_aniso_reach(g);
    core_camera cam = {.eye = {c[0] + 0.7 * reach, c[1] + 0.5 * reach, c[2] + 2.5 * reach},
                       .at = {c[0], c[1], c[2]},
                       .up = {0, 1, 0},
                       .fov_deg = 50,
                       .width = 192,
                       .height = 160};
    core_cpuref_image *img = core_cpuref_image_create();
    CHECK(core_cpuref_render(s, &cam, NULL, img) == 0, "render");
    int mism = 0, depth_bad = 0, norm_bad = 0, hits = 0;
    double worst = 0.0;
    for (int j = 0; j < cam.height; j++)
        for (int i = 0; i < cam.width; i++) {
            double o[3], d[3];
            core_camera_ray(&cam, i + 0.5, j + 0.5, o, d);
            double t = ray_quadric(mm, o, d, c, rho * rho);
            size_t p = (size_t)j * cam.width + i;
            int h = img->mask[p] != 0;
            if (h != (t >= 0.0)) {
                /* a silhouette pixel may go either way within the bisection width */
                double tt = -1.0, umin = 1e9;
                for (int k = 0; k <= 4000; k++) {
                    tt = k * 0.001 * 4.0 * reach;
                    double v[3] = {o[0] + tt * d[0] - c[0], o[1] + tt * d[1] - c[1],
                                   o[2] + tt * d[2] - c[2]};
                    umin = fmin(umin, quad_form(mm, v, v));
                }
                mism += fabs(umin - rho * rho) > 1e-6;
                continue;
            }
            if (!h)
                continue;
            hits++;
            double e = fabs(img->depth[p] - t) / R;
            worst = fmax(worst, e);
            depth_bad += e > 1e-7;
            double x[3] = {o[0] + t * d[0] - c[0], o[1] + t * d[1] - c[1], o[2] + t * d[2] - c[2]};
            double nrm[3] = {0, 0, 0}, l = 0.0, dot = 0.0;
            for (int a = 0; a < 3; a++) {
                for (int b = 0; b < 3; b++)
                    nrm[a] += mm[a][b] * x[b];
                l += nrm[a] * nrm[a];
            }
            for (int a = 0; a < 3; a++)
                dot += nrm[a] / sqrt(l) * img->normal[3 * p + a];
            norm_bad += dot < 1.0 - 1e-10;
        }
    CHECK(hits > 60, "lone ellipsoid (shape %d, field %d) covers pixels: %d", shape, kind, hits);
    CHECK(mism == 0, "coverage = ray-quadric (shape %d, field %d): %d off", shape, kind, mism);
    CHECK(depth_bad == 0, "depth = ray-quadric to 1e-7 R (shape %d, field %d): %d off, worst %g",
          shape, kind, depth_bad, worst);
    CHECK(norm_bad == 0, "normal = G G (x - c) direction (shape %d, field %d): %d off", shape, kind,
          norm_bad);
    core_cpuref_image_destroy(img);
    core_nodeset_destroy(s);
}

/* The eye inside a pancake: inside, and the hit of a second pancake in front is its entry. */
static void check_eye_inside(void)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = 0.4f;
    core_nodeset_add(s, 0, 0, 0, 0.5f, 1.0f, 0);
    core_nodeset_add(s, 0, 0, -3.0f, 0.5f, 1.0f, 0);
    double Q[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, a[3] = {1.0, 1.0, 1.0 / 16.0};
    float g[12];
    aniso_matrix(Q, a, g);
    aniso_matrix(Q, a, g + 6);
    aniso_scene_attach(s, g);
    double mm[3][3], c[3] = {0, 0, -3.0};
    gram(g, mm);
    double rho = fs_iso_radius(1.0, 1.0, s->threshold);
    int bad = 0;
    for (int q = 0; q < 200; q++) {
        double o[3] = {0.3 * (2 * urand() - 1), 0.3 * (2 * urand() - 1), 0.01 * (2 * urand() - 1)};
        double d[3] = {0.1 * (2 * urand() - 1), 0.1 * (2 * urand() - 1), -1.0};
        double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; k++)
            d[k] /= l;
        core_cpuref_hit hit;
        core_cpuref_ray(s, NULL, o, d, &hit);
        double t = ray_quadric(mm, o, d, c, rho * rho);
        bad +=
            !hit.eye_inside || (t >= 0.0) != (hit.hit != 0) || (t >= 0.0 && fabs(hit.t - t) > 1e-7);
    }
    CHECK(bad == 0, "eye inside a pancake: inside, then the far pancake's entry: %d of 200 off",
          bad);
    core_nodeset_destroy(s);
}

/* Marching cubes of a lone needle: every vertex on the iso-ellipsoid. */
static void check_mcubes(void)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = 0.4f;
    core_nodeset_add(s, 0.1f, 0.2f, -0.1f, 0.5f, 1.0f, 0);
    float g[6];
    aniso_random_matrix(&rng, 0.5, 16.0, 0, g);
    aniso_scene_attach(s, g);
    mesh_tris *m = mesh_tris_create();
    mesh_mcubes_opts op = mesh_mcubes_opts_default();
    op.refine_steps = 30;
    CHECK(mesh_mcubes_extract(s, &op, m, NULL) == 0, "mcubes");
    double mm[3][3], c[3] = {0.1, 0.2, -0.1};
    gram(g, mm);
    double rho = fs_iso_radius(1.0, 1.0, s->threshold), worst = 0.0;
    for (uint32_t v = 0; v < m->nverts; v++) {
        double x[3] = {m->pos[3 * v] - c[0], m->pos[3 * v + 1] - c[1], m->pos[3 * v + 2] - c[2]};
        worst = fmax(worst, fabs(sqrt(quad_form(mm, x, x)) - rho));
    }
    CHECK(m->nverts > 100, "needle mesh has vertices: %u", m->nverts);
    CHECK(worst < 1e-5, "mesh vertices on the iso-ellipsoid: worst |sqrt(u) - rho| %g", worst);
    /* a scene of blending kernels (what --mesh-out meshes, view_mesh.c): every vertex on
     * {S^ = T} of the field the CPU reference draws (core_field_eval_scene) */
    random_aniso_scene(s, 60, 0.6, 16.0);
    s->threshold = 0.3f;
    CHECK(mesh_mcubes_extract(s, &op, m, NULL) == 0, "mcubes of 60 kernels");
    double fworst = 0.0;
    for (uint32_t v = 0; v < m->nverts; v++) {
        double x[3] = {m->pos[3 * v], m->pos[3 * v + 1], m->pos[3 * v + 2]};
        fworst = fmax(fworst, fabs(core_field_eval_scene(s, x, NULL) - s->threshold));
    }
    CHECK(m->nverts > 1000, "60-kernel mesh has vertices: %u", m->nverts);
    /* the vertex is bisected to 2^-30 of a cell, then rounded to float (|x| <= 2, slope
     * <= ~40 / R): |f| well below 1e-4 */
    CHECK(fworst < 1e-4, "mesh vertices on {S^ = T}: worst |S^ - T| %g", fworst);
    mesh_tris_destroy(m);
    core_nodeset_destroy(s);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--help") == 0) {
        printf("usage: test_core_aniso\n");
        return 0;
    }
    check_reach();
    check_kept_reach();
    check_values();
    check_sums();
    for (int shape = 0; shape < 3; shape++) {
        check_cpuref_lone(CORE_FIELD_BOUNDED, shape);
        check_cpuref_lone(CORE_FIELD_CLASSIC, shape);
    }
    check_eye_inside();
    check_mcubes();
    return test_finish("test_core_aniso");
}
