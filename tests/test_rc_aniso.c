/* test_rc_aniso: the GL ray caster on anisotropic kernels (K(|G (x - c)|), RC_ANISO) against
 * the CPU reference in double: depth RMS <= 1e-5 R and unambiguous coverage mismatch <= 0.01 %
 * (the issue's limits; the isotropic path's own bounds in test_rc_cpuref.c are the same
 * order), on the three paths (screen tiles, linked lists, box fragments) and the brute-force
 * pass, for both fields; needles, pancakes and three-axis kernels up to kappa(G) = 16 (the
 * bound frames are held to), rotated at random; a jittered fluid block and the dam-break 1k
 * frame with random kernels; the stability cases (grazing needle, pancake edge-on, a neck
 * between pancakes, the eye inside a pancake: no unambiguous pixel off); the exit cast
 * against the reference's reversed rays. A lone rotated ellipsoid is also checked against
 * the ray-quadric intersection directly. */
#include "aniso_test_util.h"
#include "check.h"
#include "field.h"
#include "field_spec.h"
#include "metrics.h"
#include "rc_test_util.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define ANISO_COVERAGE_PCT 0.01 /* % of pixels, unambiguous in the reference */
#define ANISO_DEPTH_RMS 1e-5    /* R */

static uint64_t rng = 0x8CB92BA72F3D8DD7ull;
/* Stability cases (test_stability.c's rule for the exact methods): no unambiguous pixel
 * off at all, and the largest depth error within test_rc_cpuref.c's EXACT_DEPTH_MAX. */
static int strict;
#define EXACT_DEPTH_MAX 1e-4 /* R */

static const char *path_name(int p)
{
    return p == RC_PATH_TILES ? "tiles" : (p == RC_PATH_LINKED ? "linked" : "boxes");
}

static int knn_k = 16;        /* rc_opts.knn_k of the next compare (RC_SUM_KNN) */
static int assert_limits = 1; /* 0: the approximations are measured, not held to the limits */

/* GL (path p, sum) against the reference image; returns the metrics. */
static core_metrics compare(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                            const core_cpuref_image *ref, int path, rc_sum sum, const char *name)
{
    rc_opts o = rc_opts_default();
    o.sum = sum;
    o.knn_k = knn_k;
    o.pixel_lists = path;
    float *depth, *normal;
    uint8_t *mask;
    rc_stats st;
    core_metrics m;
    memset(&m, 0, sizeof m);
    int rc = rct_render_read(r, s, c, &o, &st, &depth, &normal, &mask);
    CHECK(rc == 0, "%s: render expected 0, got %d (%s)", name, rc, rc_renderer_error(r));
    if (rc == 0)
        rc = core_metrics_compare(ref, mask, depth, normal, ref->r_min, &m);
    CHECK(rc == 0, "%s: metrics expected 0, got %d", name, rc);
    printf("%-30s %-6s%s: coverage %.4f %% (%llu px, %.4f %% unambiguous), depth rms %.2e max "
           "%.2e R, normal mean %.2e max %.3f deg\n",
           name, path_name(path),
           sum == RC_SUM_BRUTE     ? " brute"
           : sum == RC_SUM_KNN     ? " knn"
           : sum == RC_SUM_AMBIENT ? " ambient"
                                   : "",
           m.mismatch_pct, (unsigned long long)m.mismatch, m.mismatch_unamb_pct, m.depth_rms,
           m.depth_max, m.normal_mean_deg, m.normal_max_deg);
    CHECK(m.nan_pixels == 0, "%s: expected no NaN/Inf pixels, got %llu", name,
          (unsigned long long)m.nan_pixels);
    if (!assert_limits) {
        free(depth);
        free(normal);
        free(mask);
        return m;
    }
    CHECK(m.mismatch_unamb_pct <= ANISO_COVERAGE_PCT,
          "%s (%s): unambiguous coverage mismatch expected <= %g %%, got %.4f %% (%llu px)", name,
          path_name(path), ANISO_COVERAGE_PCT, m.mismatch_unamb_pct,
          (unsigned long long)m.mismatch_unamb);
    CHECK(m.depth_rms <= ANISO_DEPTH_RMS, "%s (%s): depth RMS expected <= %g R, got %.3g R", name,
          path_name(path), ANISO_DEPTH_RMS, m.depth_rms);
    /* a wrong gradient turns normals by degrees; these are far above float rounding */
    CHECK(m.normal_mean_deg <= 0.01 && m.normal_max_deg <= 1.0,
          "%s (%s): normal error expected mean <= 0.01, max <= 1 deg, got %.3g, %.3g", name,
          path_name(path), m.normal_mean_deg, m.normal_max_deg);
    if (strict) {
        CHECK(m.mismatch_unamb == 0, "%s (%s): expected no unambiguous pixel off, got %llu", name,
              path_name(path), (unsigned long long)m.mismatch_unamb);
        CHECK(m.depth_max <= EXACT_DEPTH_MAX,
              "%s (%s): max depth error expected <= %g R, got %.3g R", name, path_name(path),
              EXACT_DEPTH_MAX, m.depth_max);
    }
    free(depth);
    free(normal);
    free(mask);
    return m;
}

static void run_scene(rc_renderer *r, const core_nodeset *s, const core_camera *c, const char *name,
                      int brute)
{
    core_cpuref_image *ref = core_cpuref_image_create();
    int rc = core_cpuref_render(s, c, NULL, ref);
    CHECK(rc == 0, "%s: cpuref expected 0, got %d", name, rc);
    printf("%s: %u nodes, %dx%d, reference hits %lu, ambiguous %lu\n", name, s->count, c->width,
           c->height, (unsigned long)ref->hits, (unsigned long)ref->ambiguous_count);
    CHECK(ref->hits > 0, "%s: the reference should hit", name);
    compare(r, s, c, ref, RC_PATH_TILES, RC_SUM_EXACT, name);
    compare(r, s, c, ref, RC_PATH_LINKED, RC_SUM_EXACT, name);
    compare(r, s, c, ref, RC_PATH_BOXES, RC_SUM_EXACT, name);
    if (brute)
        compare(r, s, c, ref, RC_PATH_BOXES, RC_SUM_BRUTE, name);
    core_cpuref_image_destroy(ref);
}

/* The ambient grid's sums on ellipsoids (rc_ambient.c splats K(|G (x - c)|), rc_solve.glsl's
 * knn part takes the near kernels' own samples out again). With k at least every exact
 * list's length (a scene of a few kernels), the k nearest are every term and the grid's far
 * part is 0 up to rounding, so knn is held to the exact limits: a grid or a near part drawn
 * with spheres would leave a far part of the size of a kernel. The ambient grid alone is an
 * approximation (its voxels are coarser than the kernels): measured, and required to draw
 * (no refusal, no NaN) and to cover the same object within a few per cent of the pixels. */
static void ambient_sums(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                         const char *name)
{
    core_cpuref_image *ref = core_cpuref_image_create();
    int rc = core_cpuref_render(s, c, NULL, ref);
    CHECK(rc == 0, "%s: cpuref expected 0, got %d", name, rc);
    knn_k = 64;
    compare(r, s, c, ref, RC_PATH_LINKED, RC_SUM_KNN, name);
    compare(r, s, c, ref, RC_PATH_BOXES, RC_SUM_KNN, name);
    knn_k = 16;
    assert_limits = 0;
    core_metrics m = compare(r, s, c, ref, RC_PATH_LINKED, RC_SUM_AMBIENT, name);
    assert_limits = 1;
    CHECK(m.mismatch_pct <= 5.0,
          "%s: the ambient grid alone expected within 5 %% of the pixels, got %.3f %%", name,
          m.mismatch_pct);
    core_cpuref_image_destroy(ref);
}

/* The lists' ellipsoids' test drops only terms that are 0 wherever node i's segments run,
 * so the image with it is the image of the lists on the bounding spheres, bit for bit
 * (depth, normal and coverage), on every path, while the lists are shorter. */
static void check_sphere_lists(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                               const char *name)
{
    size_t np = (size_t)c->width * c->height;
    static const int paths[3] = {RC_PATH_TILES, RC_PATH_LINKED, RC_PATH_BOXES};
    for (int pi = 0; pi < 3; pi++) {
        int path = paths[pi];
        float *d[2], *n[2];
        uint8_t *m[2];
        rc_stats st[2];
        for (int k = 0; k < 2; k++) {
            rc_opts o = rc_opts_default();
            o.pixel_lists = path;
            o.lists_on_demand = 0; /* every list: their entries are compared */
            rc_set_aniso_sphere_lists(r, k);
            int rc = rct_render_read(r, s, c, &o, &st[k], &d[k], &n[k], &m[k]);
            CHECK(rc == 0, "%s (%s): render expected 0, got %d", name, path_name(path), rc);
            if (rc != 0)
                return;
        }
        rc_set_aniso_sphere_lists(r, 0);
        size_t off = 0;
        for (size_t p = 0; p < np; p++)
            off += m[0][p] != m[1][p] || memcmp(&d[0][p], &d[1][p], sizeof d[0][p]) != 0 ||
                   memcmp(&n[0][3 * p], &n[1][3 * p], 3 * sizeof n[0][0]) != 0;
        printf("%-30s %-6s: lists %llu entries, %llu on the spheres; %zu pixels differ\n", name,
               path_name(path), (unsigned long long)st[0].list_entries,
               (unsigned long long)st[1].list_entries, off);
        CHECK(off == 0,
              "%s (%s): the ellipsoids' lists should give the spheres' image bit for "
              "bit, %zu pixels differ",
              name, path_name(path), off);
        CHECK(st[0].list_entries < st[1].list_entries,
              "%s (%s): the ellipsoids' lists should be shorter, %llu against %llu", name,
              path_name(path), (unsigned long long)st[0].list_entries,
              (unsigned long long)st[1].list_entries);
        for (int k = 0; k < 2; k++) {
            free(d[k]);
            free(n[k]);
            free(m[k]);
        }
        /* an eye too far for the test's widening (rc_lists.h): the spheres' lists again */
        core_camera far = *c;
        for (int k = 0; k < 3; k++)
            far.eye[k] = c->at[k] + 1e5 * (c->eye[k] - c->at[k]);
        rc_opts o = rc_opts_default();
        o.pixel_lists = path;
        o.lists_on_demand = 0;
        rc_stats fs;
        int rc = rct_render_read(r, s, &far, &o, &fs, &d[0], &n[0], &m[0]);
        CHECK(rc == 0 && fs.list_entries == st[1].list_entries,
              "%s (%s): with the eye far away the lists should be the spheres' (%llu), got %llu",
              name, path_name(path), (unsigned long long)st[1].list_entries,
              (unsigned long long)fs.list_entries);
        free(d[0]);
        free(n[0]);
        free(m[0]);
    }
}

/* Every node gets a random kernel of condition number up to kappa (shape by index). */
static void give_kernels(core_nodeset *s, double kappa)
{
    aniso_give_kernels(&rng, s, kappa);
}

/* The water preset's exit cast against the reference's ray cast backwards from beyond the
 * scene: its first hit is the forward ray's last exit. */
static void check_exit(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                       const char *name)
{
    rc_opts o = rc_opts_default();
    o.shading = RC_SHADE_WATER;
    o.exit_exact = 1; /* the exact cast; the default coarse one: test_rc_water */
    float *depth, *normal;
    uint8_t *mask;
    rc_stats st;
    int rc = rct_render_read(r, s, c, &o, &st, &depth, &normal, &mask);
    size_t np = (size_t)c->width * c->height;
    float *ex = xmalloc_array(np, sizeof *ex);
    CHECK(rc == 0 && rc_read_exit(r, ex) == 0, "%s: water render and exit read", name);
    double far = 0.0;
    for (int k = 0; k < 8; k++) {
        double p[3] = {k & 1 ? s->bounds_max[0] : s->bounds_min[0],
                       k & 2 ? s->bounds_max[1] : s->bounds_min[1],
                       k & 4 ? s->bounds_max[2] : s->bounds_min[2]};
        double l = 0.0;
        for (int a = 0; a < 3; a++)
            l += (p[a] - c->eye[a]) * (p[a] - c->eye[a]);
        far = fmax(far, 1.01 * sqrt(l));
    }
    long both = 0, bad = 0, miss = 0;
    double emax = 0.0;
    for (int j = 0; j < c->height; j++)
        for (int i = 0; i < c->width; i++) {
            double o3[3], d[3], ob[3], db[3];
            core_camera_ray(c, i + 0.5, j + 0.5, o3, d);
            for (int a = 0; a < 3; a++) {
                ob[a] = o3[a] + far * d[a];
                db[a] = -d[a];
            }
            core_cpuref_hit h;
            core_cpuref_ray(s, NULL, ob, db, &h);
            size_t px = (size_t)j * c->width + i;
            if (h.ambiguous)
                continue;
            int gl = ex[px] > 0.0f;
            if (gl != h.hit) {
                miss++;
                continue;
            }
            if (!gl)
                continue;
            both++;
            double e = fabs(ex[px] - (far - h.t)) / s->nodes[0].r;
            emax = fmax(emax, e);
            bad += e > 1e-4;
        }
    printf("%s: exit cast on %ld pixels, %ld coverage off, max |t - t_ref| %.2e R\n", name, both,
           miss, emax);
    CHECK(both > 50, "%s: exits found on %ld pixels", name, both);
    CHECK(miss * 10000 <= (long)np, "%s: exit coverage off at %ld of %zu pixels", name, miss, np);
    CHECK(bad == 0, "%s: exit t off by more than 1e-4 R at %ld of %ld pixels (max %.3g R)", name,
          bad, both, emax);
    free(ex), free(depth), free(normal), free(mask);
}

/* A lone rotated ellipsoid: GL depth against the ray-quadric intersection in double. */
static void check_lone(rc_renderer *r, int shape)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = 0.4f;
    const double R = 0.5;
    core_nodeset_add(s, 0.1f, 0.2f, -0.05f, (float)R, 1.0f, 0);
    float g[6];
    aniso_random_matrix(&rng, R, 16.0, shape, g);
    aniso_scene_attach(s, g);
    core_camera c;
    rct_camera(&c, s, 160, 120);
    rc_opts o = rc_opts_default();
    float *depth, *normal;
    uint8_t *mask;
    rc_stats st;
    int rc = rct_render_read(r, s, &c, &o, &st, &depth, &normal, &mask);
    CHECK(rc == 0, "lone shape %d: render", shape);
    double m6[6], rho2 = 1.0 - sqrt(0.4), cc[3] = {0.1f, 0.2f, -0.05f};
    fs_aniso_gram(g, m6);
    double M[3][3] = {{m6[0], m6[1], m6[2]}, {m6[1], m6[3], m6[4]}, {m6[2], m6[4], m6[5]}};
    long hits = 0, cov = 0;
    double emax = 0.0, esum = 0.0;
    for (int j = 0; j < c.height; j++)
        for (int i = 0; i < c.width; i++) {
            double o3[3], d[3];
            core_camera_ray(&c, i + 0.5, j + 0.5, o3, d);
            double v[3] = {o3[0] - cc[0], o3[1] - cc[1], o3[2] - cc[2]}, Md[3], Mv[3];
            for (int a = 0; a < 3; a++) {
                Md[a] = M[a][0] * d[0] + M[a][1] * d[1] + M[a][2] * d[2];
                Mv[a] = M[a][0] * v[0] + M[a][1] * v[1] + M[a][2] * v[2];
            }
            double A = d[0] * Md[0] + d[1] * Md[1] + d[2] * Md[2];
            double B = 2.0 * (d[0] * Mv[0] + d[1] * Mv[1] + d[2] * Mv[2]);
            double C = v[0] * Mv[0] + v[1] * Mv[1] + v[2] * Mv[2] - rho2;
            double disc = B * B - 4.0 * A * C;
            size_t px = (size_t)j * c.width + i;
            int want = disc > 0.0;
            if (fabs(disc) < 4e-3 * A * rho2) /* the rim (|u_min - rho^2| < 1e-3 rho^2) */
                continue;
            if (want != (mask[px] != 0)) {
                cov++;
                continue;
            }
            if (!want)
                continue;
            double t = (-B - sqrt(disc)) / (2.0 * A);
            double e = fabs(depth[px] - t) / R;
            emax = fmax(emax, e);
            esum += e * e;
            hits++;
        }
    double erms = hits ? sqrt(esum / hits) : 0.0;
    printf("lone ellipsoid shape %d: %ld pixels, %ld coverage off, depth error rms %.2e max "
           "%.2e R\n",
           shape, hits, cov, erms, emax);
    CHECK(hits > 50 && cov == 0, "lone shape %d: coverage = ray-quadric, %ld off of %ld", shape,
          cov, hits);
    /* RMS: the issue's limit; max: test_rc_cpuref.c's EXACT_DEPTH_MAX */
    CHECK(erms <= ANISO_DEPTH_RMS && emax <= 1e-4,
          "lone shape %d: depth = ray-quadric, rms %.3g R (<= %g), max %.3g R (<= 1e-4)", shape,
          erms, ANISO_DEPTH_RMS, emax);
    free(depth), free(normal), free(mask);
    check_exit(r, s, &c,
               shape == 0 ? "lone needle" : (shape == 1 ? "lone pancake" : "lone 3-axis"));
    core_nodeset_destroy(s);
}

/* A camera at eye looking at at, n x n pixels, fov degrees. */
static void look(core_camera *c, const double eye[3], const double at[3], double fov, int n)
{
    memset(c, 0, sizeof *c);
    memcpy(c->eye, eye, sizeof c->eye);
    memcpy(c->at, at, sizeof c->at);
    c->up[1] = 1.0;
    c->fov_deg = fov;
    c->width = c->height = n;
}

/* Node i gets the kernel with semi-axes a along the columns of the rotation q. */
static void set_kernel(core_nodeset *s, uint32_t i, const double q[9], const double a[3])
{
    float g[6];
    aniso_matrix(q, a, g);
    if (!s->has_aniso) { /* the first: every node a sphere until set */
        float *all = xmalloc_array(s->count, 6 * sizeof *all);
        for (uint32_t k = 0; k < s->count; k++) {
            float d = 1.0f / s->nodes[k].r;
            const float sph[6] = {d, 0, 0, d, 0, d};
            memcpy(all + 6 * k, sph, sizeof sph);
        }
        aniso_scene_attach(s, all);
        free(all);
    }
    memcpy(s->aniso + 6 * (size_t)i, g, sizeof g);
    core_nodeset_update_bounds(s);
}

/* The stability cases of anisotropic kernels (kappa(G) = 16, the frames' bound): grazing rays
 * along a needle's and a pancake's silhouette, a pancake seen edge-on, the thin neck between
 * two pancakes about to separate, and the eye inside a flattened kernel. */
static void stability(rc_renderer *r)
{
    const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double q[9];
    core_camera c;
    core_nodeset *s = core_nodeset_create();
    strict = 1;
    for (int f = 0; f < 2; f++) {
        core_field fd = f ? CORE_FIELD_CLASSIC : CORE_FIELD_BOUNDED;
        const float T = f ? 0.5f : 0.3f;
        const char *fs = f ? " (classic)" : "";
        char name[96];
        double rho = fs_iso_radius(1.0, 1.0, T); /* a lone kernel's surface: u = rho^2 */

        /* a rotated needle (axes 2.52, 0.63, 0.63: volume of R = 1) with a sphere beside it,
         * the camera zoomed onto the needle's upper silhouette */
        core_nodeset_clear(s);
        s->field = fd;
        s->threshold = T;
        core_nodeset_add(s, 0, 0, 0, 1, 1, 0);
        core_nodeset_add(s, 1.2f, 0.3f, 0, 1, 1, 0);
        aniso_random_rotation(&rng, q);
        set_kernel(s, 0, q, (double[3]){2.52, 0.63, 0.63});
        {
            core_cpuref_hit h;
            double o[3] = {0, 3, 0}, d[3] = {0, -1, 0};
            core_cpuref_ray(s, NULL, o, d, &h);
            double top = 3 - h.t;
            look(&c, (double[3]){0, top, 4}, (double[3]){0, top, 0}, 1.0, 96);
        }
        snprintf(name, sizeof name, "grazing needle%s", fs);
        run_scene(r, s, &c, name, 1);

        /* a pancake (axes 1.59, 1.59, 0.1: kappa 16) seen edge-on, tilted a little */
        core_nodeset_clear(s);
        s->field = fd;
        s->threshold = T;
        core_nodeset_add(s, 0, 0, 0, 1, 1, 0);
        {
            double t = 0.02, ct = cos(t), st = sin(t); /* about x: the flat face near the view */
            double rx[9] = {1, 0, 0, 0, ct, -st, 0, st, ct};
            set_kernel(s, 0, rx, (double[3]){1.59, 0.1, 1.59});
        }
        look(&c, (double[3]){0.3, 0.02, 5}, (double[3]){0.3, 0, 0}, 6.0, 96);
        snprintf(name, sizeof name, "pancake edge-on%s", fs);
        run_scene(r, s, &c, name, 1);

        /* two parallel pancakes stacked along their short axis, their gap where the neck
         * between them is about to open: the field at the midpoint reaches T at gap d0
         * (found by bisection on the reference's field), placed 0.5 % closer */
        core_nodeset_clear(s);
        s->field = fd;
        s->threshold = T;
        core_nodeset_add(s, 0, 0, 0, 1, 1, 0);
        core_nodeset_add(s, 0, 0.2f, 0, 1, 1, 0);
        set_kernel(s, 0, I, (double[3]){1.59, 0.1, 1.59});
        set_kernel(s, 1, I, (double[3]){1.59, 0.1, 1.59});
        {
            double lo = 0.0, hi = 0.2;
            for (int it = 0; it < 60; it++) {
                double mid = 0.5 * (lo + hi);
                s->nodes[1].y = (float)mid;
                double x[3] = {0, 0.5 * (double)s->nodes[1].y, 0};
                if (core_field_eval_scene(s, x, NULL) >= T)
                    lo = mid;
                else
                    hi = mid;
            }
            s->nodes[1].y = (float)(0.995 * lo);
            core_nodeset_update_bounds(s);
        }
        look(&c, (double[3]){0, 0.5 * s->nodes[1].y, 4}, (double[3]){0, 0.5 * s->nodes[1].y, 0},
             8.0, 96);
        snprintf(name, sizeof name, "pancake neck%s", fs);
        run_scene(r, s, &c, name, 1);

        /* the eye inside a flattened kernel: a pancake around the eye, a cluster of rotated
         * kernels in front seen through it */
        core_nodeset_clear(s);
        s->field = fd;
        s->threshold = T;
        core_nodeset_add(s, 0, 0, 2.0f, 1, 1, 0);
        for (int k = 0; k < 6; k++)
            core_nodeset_add(s, (float)(0.5 * (k % 3) - 0.5), (float)(0.4 * (k / 3) - 0.2), -1.0f,
                             0.6f, 1, 0);
        set_kernel(s, 0, I, (double[3]){1.59, 1.59, 0.1});
        for (int k = 1; k < 7; k++) {
            aniso_random_rotation(&rng, q);
            set_kernel(s, (uint32_t)k, q, (double[3]){0.95, 0.6, 0.24});
        }
        {
            double eye[3] = {0.1, 0.05, 2.0 + 0.02}, x[3] = {eye[0], eye[1], eye[2]};
            CHECK(core_field_eval_scene(s, x, NULL) >= T,
                  "eye inside a pancake%s: the eye should be inside (rho %.3f)", fs, rho);
            look(&c, eye, (double[3]){0, 0, -1.0}, 50.0, 96);
        }
        snprintf(name, sizeof name, "eye inside a pancake%s", fs);
        run_scene(r, s, &c, name, 1);
    }
    strict = 0;
    core_nodeset_destroy(s);
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 64, 64);
    if (!r)
        return test_finish("test_rc_aniso");
    for (int shape = 0; shape < 3; shape++)
        check_lone(r, shape);
    stability(r);

    core_nodeset *s = core_nodeset_create();
    core_camera c;
    s->threshold = 0.3f;
    core_nodeset_add(s, -0.35f, 0.0f, 0.0f, 1.0f, 1.0f, 0.0f);
    core_nodeset_add(s, 0.35f, 0.05f, 0.0f, 1.0f, 1.0f, 1.0f);
    core_nodeset_add(s, 0.0f, 0.55f, 0.1f, 0.8f, 1.0f, 0.5f);
    give_kernels(s, 16.0);
    rct_camera(&c, s, 128, 128);
    run_scene(r, s, &c, "three kernels", 1);
    ambient_sums(r, s, &c, "three kernels");
    s->field = CORE_FIELD_CLASSIC;
    s->threshold = 0.5f;
    run_scene(r, s, &c, "three kernels classic", 1);
    ambient_sums(r, s, &c, "three kernels classic");
    s->field = CORE_FIELD_BOUNDED;
    /* strengths other than 1: the gather reads a kernel's s from its matrix texel (g1.w,
     * rc_prepare.c), shade() from the node's; every other scene here has s = 1 throughout */
    s->threshold = 0.3f;
    s->nodes[0].s = 0.6f;
    s->nodes[1].s = 1.7f;
    s->nodes[2].s = 1.2f;
    run_scene(r, s, &c, "three kernels, strengths 0.6 1.7 1.2", 1);

    rct_poster(s, 100, 12345);
    give_kernels(s, 16.0);
    rct_camera(&c, s, 128, 128);
    /* the brute-force pass too: its segments span the scene, so its one scale is that of
     * the thinnest support (a random kernel's shortest axis is down to 1/16 of its bound) */
    run_scene(r, s, &c, "poster 100 aniso", 1);

    rct_block(s, 12, 8, 10, 0.05, 99);
    give_kernels(s, 16.0);
    rct_camera(&c, s, 160, 120);
    run_scene(r, s, &c, "fluid block 960 aniso", 0);
    check_exit(r, s, &c, "fluid block 960 aniso");
    check_sphere_lists(r, s, &c, "fluid block 960 aniso");

    const char *src = getenv("BLOBCAST_SRC");
    char err[256], path[1024];
    snprintf(path, sizeof path, "%s/bench/scenes/dambreak1k.csv", src ? src : ".");
    if (core_nodeset_load_nodes(s, path, -1.0f, -1.0f, err, sizeof err) == 0) {
        give_kernels(s, 4.0);
        rct_camera(&c, s, 160, 120);
        run_scene(r, s, &c, "dambreak 1k aniso", 0);
        check_sphere_lists(r, s, &c, "dambreak 1k aniso");
    } else {
        CHECK(0, "dambreak 1k: %s", err);
    }
    core_nodeset_destroy(s);
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_rc_aniso");
}
