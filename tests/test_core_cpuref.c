/* test_core_cpuref: the CPU reference (cpuref.h) against closed forms: a lone node is a
 * sphere of radius rho (depth to 2e-9 R, normals radial to 5e-6 deg), two nodes' bisector and axis
 * roots, thin grazing penetrations found even with coarse sampling, the eye-inside rule, the image
 * path equal to the single-ray path, and bounded vs classic sanity. Timings are printed for
 * information only. */
#include "bc_clock.h"
#include "camera.h"
#include "check.h"
#include "cpuref.h"
#include "field.h"
#include "nodeset.h"

#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

static uint64_t rng = 0x2545F4914F6CDD1Dull;
static double urand(void)
{
    return check_urand(&rng);
}

static double now_ms(void)
{
    return bc_clock_ms(CLOCK_MONOTONIC);
}

/* Analytic first intersection of the unit ray with a sphere; -1 when none (eye outside). */
static double ray_sphere(const double o[3], const double d[3], const double c[3], double rho,
                         double *m_out)
{
    double oc[3] = {c[0] - o[0], c[1] - o[1], c[2] - o[2]};
    double tc = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2];
    double m2 = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - tc * tc;
    *m_out = sqrt(m2 > 0 ? m2 : 0);
    if (m2 >= rho * rho)
        return -1.0;
    return tc - sqrt(rho * rho - m2);
}

static void lone_node(core_field kind, double R, double st, double T)
{
    core_nodeset *s = core_nodeset_create();
    s->field = kind;
    s->threshold = (float)T;
    float c[3] = {0.25f, -0.125f, 0.5f};
    core_nodeset_add(s, c[0], c[1], c[2], (float)R, (float)st, 0);
    double rho = core_iso_radius((float)R, (float)st, (float)T);
    double cd[3] = {c[0], c[1], c[2]};
    core_camera cam = {.eye = {cd[0] + 0.7 * R, cd[1] + 0.5 * R, cd[2] + 3.0 * R},
                       .at = {cd[0], cd[1], cd[2]},
                       .up = {0, 1, 0},
                       .fov_deg = 40,
                       .width = 96,
                       .height = 80};
    core_cpuref_image *img = core_cpuref_image_create();
    CHECK(core_cpuref_render(s, &cam, NULL, img) == 0, "render");
    int mism = 0, depth_bad = 0, norm_bad = 0, hits = 0;
    double worst_d = 0, worst_n = 0;
    for (int j = 0; j < cam.height; j++)
        for (int i = 0; i < cam.width; i++) {
            size_t p = (size_t)j * cam.width + i;
            double o[3], d[3], m;
            core_camera_ray(&cam, i + 0.5, j + 0.5, o, d);
            double t = ray_sphere(o, d, cd, rho, &m);
            int ref_hit = t > 0;
            /* a pixel whose ray passes within 1e-9 R of the silhouette may go either way */
            if (fabs(m - rho) < 1e-9 * R)
                continue;
            if (ref_hit != (img->mask[p] != 0)) {
                mism++;
                continue;
            }
            if (!ref_hit)
                continue;
            hits++;
            double e = fabs(img->depth[p] - t) / R;
            worst_d = fmax(worst_d, e);
            depth_bad += e > 2e-9; /* achieved 4.7e-10 R */
            double x[3] = {o[0] + t * d[0] - cd[0], o[1] + t * d[1] - cd[1],
                           o[2] + t * d[2] - cd[2]};
            double l = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
            double dot = 0;
            for (int k = 0; k < 3; k++)
                dot += x[k] / l * img->normal[3 * p + k];
            double ang = acos(fmin(1.0, dot)) * 180 / M_PI;
            worst_n = fmax(worst_n, ang);
            norm_bad += ang > 5e-6; /* achieved 1.5e-6 deg, silhouette pixels included */
        }
    CHECK(hits > 500, "lone node covers pixels: %d", hits);
    CHECK(mism == 0, "lone node mask = analytic sphere: %d mismatches", mism);
    CHECK(depth_bad == 0, "lone node depth within 2e-9 R: %d off, worst %g R", depth_bad, worst_d);
    CHECK(norm_bad == 0, "lone node normals radial: %d off, worst %g deg", norm_bad, worst_n);
    printf("lone node (%s, R %g, s %g, T %g): %d hits, worst depth %.3g R, worst normal %.3g "
           "deg\n",
           kind == CORE_FIELD_CLASSIC ? "classic" : "bounded", R, st, T, hits, worst_d, worst_n);
    core_cpuref_image_destroy(img);
    core_nodeset_destroy(s);
}

/* 1D bisection of the closed-form classic field on the x axis of two nodes. */
static double two_axis_root_classic(double a, double T)
{
    /* from x = -2 (outside) inward; root where (1-(x+a)^2)^2 + (1-(x-a)^2)^2 = T */
    double lo = -1.0 - a, hi = 0.0;
    for (int it = 0; it < 200; it++) {
        double x = 0.5 * (lo + hi);
        double k1 = fabs(x + a) < 1 ? pow(1 - (x + a) * (x + a), 2) : 0;
        double k2 = fabs(x - a) < 1 ? pow(1 - (x - a) * (x - a), 2) : 0;
        if (k1 + k2 >= T)
            hi = x;
        else
            lo = x;
    }
    return 0.5 * (lo + hi);
}

static void two_nodes(void)
{
    core_nodeset *s = core_nodeset_create();
    const double a = 0.25, T = 0.3;
    s->threshold = (float)T;
    core_nodeset_add(s, (float)-a, 0, 0, 1, 1, 0);
    core_nodeset_add(s, (float)a, 0, 0, 1, 1, 0);
    core_cpuref_hit h;
    /* perpendicular to the axis through the midpoint, from y = 3 down: K1 = K2 = k there, so
     * bounded: a^2 + y^2 = rho^2 (rho of a lone node); classic: 2k = T */
    double o[3] = {0, 3, 0}, d[3] = {0, -1, 0};
    double Tf = (float)T;
    s->field = CORE_FIELD_BOUNDED;
    CHECK(core_cpuref_ray(s, NULL, o, d, &h) == 0 && h.hit, "bisector ray hits (bounded)");
    double yb = sqrt(1 - sqrt(Tf) - a * a);
    CHECK_NEAR(h.t, 3 - yb, 1e-8);
    CHECK_NEAR(h.normal[1], 1.0, 1e-9);
    s->field = CORE_FIELD_CLASSIC;
    CHECK(core_cpuref_ray(s, NULL, o, d, &h) == 0 && h.hit, "bisector ray hits (classic)");
    double yc = sqrt(1 - sqrt(Tf / 2) - a * a);
    CHECK_NEAR(h.t, 3 - yc, 1e-8);
    /* along the axis from x = -3: bounded sees only node 1 near its outer iso point (node 2's
     * support ends at x = a - 1 = -0.75 > -a - rho), classic has the closed-form root */
    double o2[3] = {-3, 0, 0}, d2[3] = {1, 0, 0};
    s->field = CORE_FIELD_BOUNDED;
    CHECK(core_cpuref_ray(s, NULL, o2, d2, &h) == 0 && h.hit, "axis ray hits (bounded)");
    double rho = core_iso_radius(1, 1, Tf);
    CHECK_NEAR(h.t, 3 - a - rho, 1e-8);
    CHECK_NEAR(h.normal[0], -1.0, 1e-9);
    s->field = CORE_FIELD_CLASSIC;
    CHECK(core_cpuref_ray(s, NULL, o2, d2, &h) == 0 && h.hit, "axis ray hits (classic)");
    CHECK_NEAR(h.t, 3 + two_axis_root_classic(a, Tf), 1e-8);
    /* closer nodes (a = 1/8): node 2's support reaches node 1's outer iso point, so the
     * classic sum bulges out beyond the lone-node radius, to its closed-form root */
    const double a2 = 0.125;
    s->nodes[0].x = (float)-a2;
    s->nodes[1].x = (float)a2;
    core_nodeset_update_bounds(s);
    CHECK(core_cpuref_ray(s, NULL, o2, d2, &h) == 0 && h.hit, "axis ray hits (classic, a/2)");
    CHECK_NEAR(h.t, 3 + two_axis_root_classic(a2, Tf), 1e-8);
    CHECK(3 + two_axis_root_classic(a2, Tf) < 3 - a2 - rho - 0.01,
          "classic hit nearer than the lone-node sphere: %g vs %g",
          3 + two_axis_root_classic(a2, Tf), 3 - a2 - rho);
    core_nodeset_destroy(s);
}

/* Grazing rays whose chord through the sphere is far shorter than the sample step: the
 * local-maximum search must still find the entry. */
static void grazing(void)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = 0.3f;
    core_nodeset_add(s, 0, 0, 0, 1, 1, 0);
    double rho = core_iso_radius(1, 1, (float)0.3);
    core_cpuref_opts op = core_cpuref_opts_default();
    op.samples_per_r = 2; /* step R/2 */
    int missed = 0, bad = 0;
    for (int k = 1; k <= 20; k++) {
        double m = rho * (1 - pow(10, -k * 0.3)); /* chord 2 sqrt(rho^2 - m^2) down to ~1e-3 */
        double o[3] = {-3, m, 0}, d[3] = {1, 0, 0};
        core_cpuref_hit h;
        core_cpuref_ray(s, &op, o, d, &h);
        double t = 3 - sqrt(rho * rho - m * m);
        if (!h.hit)
            missed++;
        else if (fabs(h.t - t) > 1e-7)
            bad++;
    }
    CHECK(missed == 0, "grazing rays hit with coarse sampling: %d missed", missed);
    CHECK(bad == 0, "grazing rays' depth: %d off", bad);
    /* and a ray that just misses is flagged ambiguous when within amb_eps, not when far (the
     * classic field: its candidate segment is the support ball, so the near miss is seen) */
    s->field = CORE_FIELD_CLASSIC;
    double o[3] = {-3, rho * (1 + 1e-9), 0}, d[3] = {1, 0, 0};
    core_cpuref_hit h;
    core_cpuref_ray(s, NULL, o, d, &h);
    CHECK(!h.hit && h.ambiguous, "near miss by 1e-9 rho: hit %d ambiguous %d", h.hit, h.ambiguous);
    double o2[3] = {-3, rho * 1.05, 0};
    core_cpuref_ray(s, NULL, o2, d, &h);
    CHECK(!h.hit && !h.ambiguous, "clear miss: hit %d ambiguous %d", h.hit, h.ambiguous);
    double o3[3] = {-3, 0.2, 0};
    core_cpuref_ray(s, NULL, o3, d, &h);
    CHECK(h.hit && !h.ambiguous, "clear hit: hit %d ambiguous %d", h.hit, h.ambiguous);
    /* the bounded field samples only the iso-ball's segment; a ray just outside it is still
     * flagged through its closest approach, a clear miss is not */
    s->field = CORE_FIELD_BOUNDED;
    core_cpuref_ray(s, NULL, o, d, &h);
    CHECK(!h.hit && h.ambiguous, "bounded near miss by 1e-9 rho: hit %d ambiguous %d", h.hit,
          h.ambiguous);
    core_cpuref_ray(s, NULL, o2, d, &h);
    CHECK(!h.hit && !h.ambiguous, "bounded clear miss: hit %d ambiguous %d", h.hit, h.ambiguous);
    core_nodeset_destroy(s);
}

static void eye_inside(void)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = 0.3f;
    core_nodeset_add(s, 0, 0, 0, 1, 1, 0);
    core_nodeset_add(s, 4, 0, 0, 1, 1, 0);
    double rho = core_iso_radius(1, 1, (float)0.3);
    core_cpuref_hit h;
    double o[3] = {0.1, 0, 0}, d[3] = {1, 0, 0};
    for (int kind = 0; kind < 2; kind++) {
        s->field = (core_field)kind;
        core_cpuref_ray(s, NULL, o, d, &h);
        CHECK(h.eye_inside, "eye inside node 0");
        CHECK(h.hit, "re-enters at node 1");
        CHECK_NEAR(h.t, 4 - rho - 0.1, 1e-8);
        double d2[3] = {-1, 0, 0};
        core_cpuref_ray(s, NULL, o, d2, &h);
        CHECK(h.eye_inside && !h.hit, "leaving into nothing: no hit (hit %d)", h.hit);
    }
    core_nodeset_destroy(s);
}

static void random_cluster(core_nodeset *s, int n, double R, double T)
{
    core_nodeset_clear(s);
    s->threshold = (float)T;
    for (int i = 0; i < n;) {
        double p[3] = {2 * urand() - 1, 2 * urand() - 1, 2 * urand() - 1};
        if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] > 1)
            continue;
        core_nodeset_add(s, (float)p[0], (float)p[1], (float)p[2], (float)R, 1, 0);
        i++;
    }
}

/* The image path (tile lists) equals the single-ray path (all nodes) pixel for pixel; the
 * depth is a root of the full-sum field; bounded vs classic sanity. */
static void image_vs_rays(void)
{
    core_nodeset *s = core_nodeset_create();
    random_cluster(s, 100, 0.45, 0.3);
    core_camera cam = {.width = 256, .height = 256, .fov_deg = 40};
    core_camera_frame_bounds(&cam, s->bounds_min, s->bounds_max);
    core_cpuref_image *img = core_cpuref_image_create();
    double t0 = now_ms();
    CHECK(core_cpuref_render(s, &cam, NULL, img) == 0, "render 100 nodes");
    double ms = now_ms() - t0;
    printf("cpuref 100 nodes 256x256 bounded: %.1f ms, %llu hits, %llu ambiguous, %.1f "
           "samples/pixel\n",
           ms, (unsigned long long)img->hits, (unsigned long long)img->ambiguous_count,
           (double)img->samples / (256.0 * 256.0));
    int diff = 0, nonroot = 0, checked = 0;
    for (int j = 0; j < cam.height; j += 3)
        for (int i = 0; i < cam.width; i += 3) {
            size_t p = (size_t)j * cam.width + i;
            double o[3], d[3];
            core_camera_ray(&cam, i + 0.5, j + 0.5, o, d);
            core_cpuref_hit h;
            core_cpuref_ray(s, NULL, o, d, &h);
            checked++;
            if (h.hit != (img->mask[p] != 0) ||
                (h.hit && fabs(h.t - img->depth[p]) > 1e-9 * 0.45)) {
                if (diff < 5)
                    fprintf(stderr,
                            "pixel (%d,%d): ray hit %d t %.17g terms %u, image hit %d t %.17g\n", i,
                            j, h.hit, h.t, h.terms, img->mask[p], img->depth[p]);
                diff++;
            }
            if (h.hit && !h.ambiguous) {
                /* a root: f changes sign across t +- 1e-7 R in the full 3D sum */
                double e = 1e-7 * 0.45;
                double xa[3], xb[3];
                for (int k = 0; k < 3; k++) {
                    xa[k] = o[k] + (h.t - e) * d[k];
                    xb[k] = o[k] + (h.t + e) * d[k];
                }
                double fa = core_field_eval(s->nodes, s->count, s->field, xa, NULL) - s->threshold;
                double fb = core_field_eval(s->nodes, s->count, s->field, xb, NULL) - s->threshold;
                nonroot += !(fa < 0 && fb >= 0);
            }
        }
    /* the two paths differ only in rounding (the unit direction is renormalised), so the
     * roots agree to the bisection tolerance */
    CHECK(diff == 0, "image = single rays: %d of %d differ", diff, checked);
    CHECK(nonroot == 0, "every unambiguous hit is a sign change of the full sum: %d not", nonroot);
    CHECK(img->hits > 10000, "the cluster covers pixels: %llu", (unsigned long long)img->hits);

    /* classic >= bounded wherever both are defined? Not in general; but the classic field
     * S = sum K >= S^ (each K_i <= sum K), so its surface encloses the bounded one: every
     * bounded hit pixel is a classic hit, at no greater depth. */
    core_cpuref_image *cl = core_cpuref_image_create();
    s->field = CORE_FIELD_CLASSIC;
    t0 = now_ms();
    core_cpuref_render(s, &cam, NULL, cl);
    printf("cpuref 100 nodes 256x256 classic: %.1f ms, %llu hits\n", now_ms() - t0,
           (unsigned long long)cl->hits);
    int viol = 0;
    for (size_t p = 0; p < (size_t)cam.width * cam.height; p++)
        if (img->mask[p] && !img->ambiguous[p] &&
            (!cl->mask[p] || cl->depth[p] > img->depth[p] + 1e-9))
            viol++;
    CHECK(viol == 0, "classic encloses bounded: %d pixels violate", viol);
    CHECK(cl->hits > img->hits, "classic covers more: %llu vs %llu", (unsigned long long)cl->hits,
          (unsigned long long)img->hits);

    /* 10k nodes at 160x120, information only */
    s->field = CORE_FIELD_BOUNDED;
    core_nodeset_clear(s);
    s->threshold = 0.3f;
    for (int i = 0; i < 10000; i++)
        core_nodeset_add(s, (float)(4 * urand() - 2), (float)(urand() - 1),
                         (float)(4 * urand() - 2), 0.12f, 1, 0);
    cam = (core_camera){.width = 160, .height = 120, .fov_deg = 40};
    core_camera_frame_bounds(&cam, s->bounds_min, s->bounds_max);
    t0 = now_ms();
    core_cpuref_render(s, &cam, NULL, img);
    printf("cpuref 10000 nodes 160x120 bounded: %.1f ms, %llu hits, %llu ambiguous\n",
           now_ms() - t0, (unsigned long long)img->hits, (unsigned long long)img->ambiguous_count);
    CHECK(img->hits > 1000, "10k slab covers pixels: %llu", (unsigned long long)img->hits);
    core_cpuref_image_destroy(cl);
    core_cpuref_image_destroy(img);
    core_nodeset_destroy(s);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--help") == 0) {
        printf("usage: test_core_cpuref\n");
        return 0;
    }
    lone_node(CORE_FIELD_BOUNDED, 1.0, 1.0, 0.3);
    lone_node(CORE_FIELD_CLASSIC, 0.37, 1.5, 0.2);
    lone_node(CORE_FIELD_BOUNDED, 0.45, 1.0, 0.3);
    two_nodes();
    grazing();
    eye_inside();
    image_vs_rays();
    return test_finish("test_core_cpuref");
}
