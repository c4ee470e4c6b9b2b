/* test_rc_cpuref.c: the GL ray caster against the exact CPU reference (cpuref.h).
 *
 * Scenes: two and three blending nodes, the poster's 100-node cluster, a fluid-like jittered
 * lattice block. For `--sum exact --solver safe` (and the brute-force pass, which uses the
 * same solver): unambiguous coverage mismatch <= 0.01 % of pixels, depth RMS <= 5e-6 R and
 * max <= 1e-4 R, normal error mean <= 5e-4 deg and max <= 0.01 deg (EXACT_* below: each a
 * margin of about 2x over the worst scene today).
 * Interior culling changes no pixel: masks equal bit for bit, depths and normals equal up
 * to float rounding (1e-5; bitwise depth differences are printed), and it must save boxes on
 * the fluid block, bounded and classic, and cull at least 1 in 5 boxes of a dam-break-like
 * lattice (R = 2.8 spacings, T = 0.4: the thin margin of simulator frames; the culled share is
 * printed); in every culled ball the exact field exceeds T at 48 sample points (the sharper
 * check: a wrongly culled ball is usually hidden by its ~10 overlapping neighbours), and the
 * culling's third-order term bound holds against finite differences. Newton's,
 * knn's and the ambient grid's errors are printed and asserted here only for NaN; their
 * per-case bounds are test_rc_stability.c's (stability_bounds.h). No GL context is a failure.
 */
#include "check.h"
#include "field.h"
#include "metrics.h"
#include "rc_cull.h"
#include "rc_lists.h"
#include "rc_test_util.h"

#include <time.h>

/* Exact (`--sum exact --solver safe`, and brute force) against the reference, bounded a
 * little above what the worst scene here achieves (metrics.h's definitions): unambiguous
 * coverage mismatch 0.0052 % (1 pixel of the fluid block, 0 elsewhere), depth RMS 2.7e-6 R
 * (dambreak 1k), max 4.5e-5 R (fluid block), normal error mean 2.4e-4 deg and max 0.005 deg
 * (dambreak 1k). Margins: coverage 1.9x (a second pixel fails), depth RMS 1.9x, max 2.2x,
 * normal mean 2.1x, max 2x. */
#define EXACT_COVERAGE_PCT 0.01
#define EXACT_DEPTH_RMS 5e-6
#define EXACT_DEPTH_MAX 1e-4
#define EXACT_NORMAL_MEAN 5e-4
#define EXACT_NORMAL_MAX 0.01

static void compare(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                    const core_cpuref_image *ref, rc_sum sum, rc_solver solver, const char *name,
                    int assert_exact, int boxes)
{
    rc_opts o = rc_opts_default();
    o.sum = sum;
    o.solver = solver;
    o.pixel_lists = !boxes; /* 1: the poster's box fragments, held to the same bounds */
    float *depth, *normal;
    uint8_t *mask;
    rc_stats st;
    int rc = rct_render_read(r, s, c, &o, &st, &depth, &normal, &mask);
    CHECK(rc == 0, "%s: render expected 0, got %d", name, rc);
    core_metrics m;
    memset(&m, 0, sizeof m);
    if (rc == 0)
        rc = core_metrics_compare(ref, mask, depth, normal, ref->r_min, &m);
    CHECK(rc == 0, "%s: metrics expected 0, got %d", name, rc);
    printf("%-28s sum=%d solver=%d%s: coverage %.4f %% (%llu px, %.4f %% unambiguous), depth rms "
           "%.2e max %.2e R, normal mean %.2e max %.3f deg, %lu frags, %.1f iters\n",
           name, sum, solver, boxes ? " boxes" : "", m.mismatch_pct, (unsigned long long)m.mismatch,
           m.mismatch_unamb_pct, m.depth_rms, m.depth_max, m.normal_mean_deg, m.normal_max_deg,
           (unsigned long)st.fragments, st.mean_iters);
    CHECK(m.nan_pixels == 0, "%s: expected no NaN/Inf hit pixels, got %llu", name,
          (unsigned long long)m.nan_pixels);
    if (assert_exact) {
        CHECK(m.mismatch_unamb_pct <= EXACT_COVERAGE_PCT,
              "%s: unambiguous coverage mismatch expected <= %g %%, got %.4f %% (%llu px)", name,
              EXACT_COVERAGE_PCT, m.mismatch_unamb_pct, (unsigned long long)m.mismatch_unamb);
        CHECK(m.depth_rms <= EXACT_DEPTH_RMS, "%s: depth RMS expected <= %g R, got %.3g R", name,
              EXACT_DEPTH_RMS, m.depth_rms);
        CHECK(m.depth_max <= EXACT_DEPTH_MAX, "%s: max depth error expected <= %g R, got %.3g R",
              name, EXACT_DEPTH_MAX, m.depth_max);
        CHECK(m.normal_mean_deg <= EXACT_NORMAL_MEAN,
              "%s: mean normal error expected <= %g deg, got %.3g deg", name, EXACT_NORMAL_MEAN,
              m.normal_mean_deg);
        CHECK(m.normal_max_deg <= EXACT_NORMAL_MAX,
              "%s: max normal error expected <= %g deg, got %.3g deg", name, EXACT_NORMAL_MAX,
              m.normal_max_deg);
    }
    free(depth);
    free(normal);
    free(mask);
}

static void run_scene(rc_renderer *r, core_nodeset *s, core_camera *c, const char *name, int brute)
{
    core_cpuref_image *ref = core_cpuref_image_create();
    int rc = core_cpuref_render(s, c, NULL, ref);
    CHECK(rc == 0, "%s: cpuref expected 0, got %d", name, rc);
    printf("%s: %u nodes, %dx%d, reference hits %lu, ambiguous %lu\n", name, s->count, c->width,
           c->height, (unsigned long)ref->hits, (unsigned long)ref->ambiguous_count);
    CHECK(ref->hits > 0, "%s: the reference should hit", name);
    compare(r, s, c, ref, RC_SUM_EXACT, RC_SOLVER_SAFE, name, 1, 0);
    compare(r, s, c, ref, RC_SUM_EXACT, RC_SOLVER_SAFE, name, 1, 1);
    compare(r, s, c, ref, RC_SUM_EXACT, RC_SOLVER_NEWTON, name, 0, 0);
    if (brute)
        compare(r, s, c, ref, RC_SUM_BRUTE, RC_SOLVER_SAFE, name, 1, 1);
    if (s->count >= 100) { /* the poster's approximations: measured, not asserted */
        compare(r, s, c, ref, RC_SUM_KNN, RC_SOLVER_NEWTON, name, 0, 0);
        compare(r, s, c, ref, RC_SUM_KNN, RC_SOLVER_SAFE, name, 0, 0);
        compare(r, s, c, ref, RC_SUM_AMBIENT, RC_SOLVER_NEWTON, name, 0, 0);
    }
    core_cpuref_image_destroy(ref);
}

static void check_culling(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                          const char *name, int expect_culled)
{
    float *d[2], *n[2];
    uint8_t *m[2];
    rc_stats st[2];
    for (int k = 0; k < 2; k++) {
        rc_opts o = rc_opts_default();
        o.cull_interior = k;
        int rc = rct_render_read(r, s, c, &o, &st[k], &d[k], &n[k], &m[k]);
        CHECK(rc == 0, "culling %d: render expected 0, got %d", k, rc);
    }
    size_t np = (size_t)c->width * c->height;
    long dm = 0, dd = 0, dn = 0, dbits = 0, hits = 0;
    for (size_t i = 0; i < np; i++) {
        hits += m[0][i] != 0;
        dm += m[0][i] != m[1][i];
        dbits += memcmp(&d[0][i], &d[1][i], sizeof d[0][i]) != 0;
        dd += fabsf(d[0][i] - d[1][i]) > 1e-5f * fmaxf(1.0f, d[0][i]);
        for (int k = 0; k < 3; k++)
            dn += fabsf(n[0][3 * i + k] - n[1][3 * i + k]) > 1e-5f;
    }
    printf("culling %s: %lu of %u boxes culled (%.1f %%, %lu drawn), %ld hit pixels, mask diffs "
           "%ld, depth diffs %ld (bitwise %ld), normal diffs %ld\n",
           name, (unsigned long)st[1].boxes_culled, s->count,
           100.0 * (double)st[1].boxes_culled / (s->count ? s->count : 1),
           (unsigned long)st[1].boxes_drawn, hits, dm, dd, dbits, dn);
    CHECK(hits > 0,
          "%s: the unculled render should hit (a comparison of empty images proves "
          "nothing), got 0 pixels",
          name);
    if (expect_culled)
        CHECK(st[1].boxes_culled > 0, "%s: culling should save boxes", name);
    CHECK(st[0].boxes_culled == 0, "no culling: expected 0 culled, got %lu",
          (unsigned long)st[0].boxes_culled);
    CHECK(dm == 0 && dd == 0 && dn == 0,
          "culling must change no pixel: %ld mask, %ld depth, %ld normal differences", dm, dd, dn);
    for (int k = 0; k < 2; k++) {
        free(d[k]);
        free(n[k]);
        free(m[k]);
    }
}

/* rc_set_cull_async: the proof runs beside the frames. The first frame of a scene draws every
 * box (it did not wait for the proof); a later frame of the same scene culls, and the culled
 * frame has the unculled one's pixels. A new scene while the proof runs
 * must neither wait nor cull with the old scene's result. Polled with short sleeps up to
 * ~60 s (a bound on a hang, not a timing: the proof takes ~0.2 ms of CPU per node). */
static void check_culling_async(rc_renderer *r, core_nodeset *s, const core_camera *c,
                                const char *name)
{
    rc_opts o = rc_opts_default();
    rc_stats st0, st;
    float *d0, *n0, *d, *n;
    uint8_t *m0, *m;
    o.cull_interior = 0;
    int rc = rct_render_read(r, s, c, &o, &st0, &d0, &n0, &m0);
    CHECK(rc == 0, "%s async: unculled render expected 0, got %d", name, rc);
    rc_set_cull_async(r, 1);
    o.cull_interior = 1;
    /* a scene of its own (moved by a few ulps), so no proof of it is cached */
    for (uint32_t i = 0; i < s->count; i++)
        s->nodes[i].x += 1e-6f;
    rc = rct_render_read(r, s, c, &o, &st, &d, &n, &m);
    CHECK(rc == 0, "%s async: first render expected 0, got %d", name, rc);
    CHECK(st.boxes_culled == 0,
          "%s async: the first frame should not wait for the proof (0 culled), got %lu culled",
          name, (unsigned long)st.boxes_culled);
    free(d), free(n), free(m);
    /* a new scene while the proof runs: drawn in full, never with the old scene's result */
    for (uint32_t i = 0; i < s->count; i++)
        s->nodes[i].x -= 1e-6f;
    rc = rct_render_read(r, s, c, &o, &st, &d, &n, &m);
    CHECK(rc == 0 && st.boxes_culled == 0,
          "%s async: a new scene while the proof runs: expected 0 culled, got %lu (rc %d)", name,
          (unsigned long)st.boxes_culled, rc);
    free(d), free(n), free(m);
    int k = 0;
    for (; k < 1200; k++) {
        rc = rct_render_read(r, s, c, &o, &st, &d, &n, &m);
        if (rc || st.boxes_culled > 0)
            break;
        free(d), free(n), free(m);
        struct timespec ts = {0, 50000000L};
        nanosleep(&ts, NULL);
    }
    CHECK(rc == 0 && st.boxes_culled > 0,
          "%s async: a later frame should cull once the proof is done, got %lu culled after %d "
          "frames (rc %d)",
          name, (unsigned long)st.boxes_culled, k, rc);
    if (rc == 0 && st.boxes_culled > 0) {
        size_t np = (size_t)c->width * c->height;
        long diff = 0;
        for (size_t i = 0; i < np; i++)
            diff += m0[i] != m[i] || fabsf(d0[i] - d[i]) > 1e-5f * fmaxf(1.0f, d0[i]);
        printf("culling async %s: %lu culled after %d more frames, %ld pixels differ\n", name,
               (unsigned long)st.boxes_culled, k + 1, diff);
        CHECK(diff == 0, "%s async: culling must change no pixel, %ld differ", name, diff);
        free(d), free(n), free(m);
    }
    free(d0), free(n0), free(m0);
    rc_set_cull_async(r, 0);
}

/* The cull test's claim checked directly on the CPU, independent of what the image shows
 * (a wrongly culled deep ball is hidden behind others): in every ball it marks inside, the
 * exact field exceeds T at 48 points (centre, 14 on the sphere, the rest random inside).
 * Returns the number culled. */
static uint32_t check_culled_inside(const core_nodeset *s, const char *name)
{
    uint32_t n = s->count;
    float *ball = xmalloc_array(n, sizeof *ball);
    uint8_t *inside = xmalloc_array(n, 1);
    rc_ball_radii(s, ball);
    rc_lists l;
    memset(&l, 0, sizeof l);
    rc_lists_build(&l, s->nodes, ball, n);
    uint32_t culled = rc_cull_interior(s->nodes, ball, &l, s->threshold, s->field, inside);
    long bad = 0, tested = 0;
    double worst = INFINITY;
    rct_state = 77;
    for (uint32_t i = 0; i < n; i++) {
        if (!inside[i])
            continue;
        for (int k = 0; k < 48; k++) {
            double d[3] = {0.0, 0.0, 0.0}, len = 1.0;
            if (k > 0 && k <= 14) { /* axes and diagonals, on the sphere */
                int a = k - 1;
                if (a < 6) {
                    d[a / 2] = a % 2 ? -1.0 : 1.0;
                } else {
                    for (int q = 0; q < 3; q++)
                        d[q] = ((a - 6) >> q) & 1 ? -1.0 : 1.0;
                    len = sqrt(3.0);
                }
            } else if (k > 14) { /* uniform in the ball by rejection */
                do {
                    for (int q = 0; q < 3; q++)
                        d[q] = 2.0 * rct_rand() - 1.0;
                } while (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 1.0);
            }
            const double p[3] = {s->nodes[i].x + ball[i] * d[0] / len,
                                 s->nodes[i].y + ball[i] * d[1] / len,
                                 s->nodes[i].z + ball[i] * d[2] / len};
            double v = core_field_eval(s->nodes, n, s->field, p, NULL);
            worst = fmin(worst, v - s->threshold);
            bad += !(v > s->threshold);
            tested++;
        }
    }
    printf("culled balls %s: %u of %u, %ld points tested, %ld with field <= T, least field - T "
           "%.4g\n",
           name, culled, n, tested, bad, culled ? worst : 0.0);
    CHECK(bad == 0, "%s: every point of a culled ball must be inside, got %ld of %ld outside", name,
          bad, tested);
    rc_lists_free(&l);
    free(ball);
    free(inside);
    return culled;
}

/* One term's polynomial along x = y + t v (R = 1, node at 0): bounded K^2 - T K, classic K,
 * K = s (1 - |x|^2)^2 also past |x| = 1. */
static double term_poly(int classic, double s, double T, const double y[3], const double v[3],
                        double t)
{
    double u = 0.0;
    for (int k = 0; k < 3; k++)
        u += (y[k] + t * v[k]) * (y[k] + t * v[k]);
    double K = s * (1.0 - u) * (1.0 - u);
    return classic ? K : K * (K - T);
}

/* rc_cull's third-order bound against a finite-difference third derivative (step 1e-3 R,
 * error ~1e-6 of the derivative's scale) at random points, directions, strengths and
 * thresholds, with u ranges around the point that hold the whole stencil. The culling's
 * proofs rest on it: a bound below the true derivative would let a part pass that dips
 * below T. */
static void check_third_bound(void)
{
    rct_state = 17;
    long bad = 0;
    double worst = 0.0;
    const double h = 1e-3;
    for (int it = 0; it < 200000; it++) {
        int classic = it % 5 == 0;
        double s = 0.2 + 2.0 * rct_rand(), T = (0.05 + 0.9 * rct_rand()) * s, y[3], v[3], len = 0.0;
        for (int k = 0; k < 3; k++) {
            y[k] = 2.4 * rct_rand() - 1.2;
            v[k] = rct_rand() - 0.5;
            len += v[k] * v[k];
        }
        len = sqrt(len);
        double umin = INFINITY, umax = 0.0;
        for (int k = 0; k < 3; k++)
            v[k] /= len;
        for (int q = -2; q <= 2; q++) { /* the stencil's u range, widened at random */
            double uq = 0.0;
            for (int k = 0; k < 3; k++)
                uq += (y[k] + q * h * v[k]) * (y[k] + q * h * v[k]);
            umin = fmin(umin, uq);
            umax = fmax(umax, uq);
        }
        umin *= 1.0 - 0.3 * rct_rand();
        umax = umax * (1.0 + 0.3 * rct_rand()) + 1e-12;
        double d3 =
            (term_poly(classic, s, T, y, v, 2 * h) - 2 * term_poly(classic, s, T, y, v, h) +
             2 * term_poly(classic, s, T, y, v, -h) - term_poly(classic, s, T, y, v, -2 * h)) /
            (2 * h * h * h);
        double b = rc_cull_third_bound(classic, umin, umax, s, T);
        worst = fmax(worst, fabs(d3) / fmax(b, 1e-300));
        bad += !(fabs(d3) <= b * (1.0 + 1e-4) + 1e-5);
    }
    printf("third-order bound: largest |P'''| / bound %.4f over 200000 samples, %ld above it\n",
           worst, bad);
    CHECK(bad == 0, "rc_cull_third_bound must bound |P'''|, got %ld of 200000 samples above it",
          bad);
}

int main(void)
{
    check_third_bound();
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 64, 64);
    if (!r)
        return test_finish("test_rc_cpuref");
    core_nodeset *s = core_nodeset_create();
    core_camera c;

    s->threshold = 0.3f;
    core_nodeset_add(s, -0.35f, 0.0f, 0.0f, 1.0f, 1.0f, 0.0f);
    core_nodeset_add(s, 0.35f, 0.05f, 0.0f, 1.0f, 1.0f, 1.0f);
    rct_camera(&c, s, 128, 128);
    run_scene(r, s, &c, "two nodes", 1);
    core_nodeset_add(s, 0.0f, 0.55f, 0.1f, 0.8f, 1.0f, 0.5f);
    rct_camera(&c, s, 128, 128);
    run_scene(r, s, &c, "three nodes", 1);
    s->field = CORE_FIELD_CLASSIC;
    s->threshold = 0.5f;
    run_scene(r, s, &c, "three nodes classic", 1);

    rct_poster(s, 100, 12345);
    rct_camera(&c, s, 128, 128);
    run_scene(r, s, &c, "poster 100", 1);

    rct_block(s, 12, 8, 10, 0.05, 99);
    rct_camera(&c, s, 160, 120);
    run_scene(r, s, &c, "fluid block 960", 0);
    /* a fluid-like lattice: the centred-form test must prove a real share of the balls */
    check_culling(r, s, &c, "fluid block", 1);
    check_culled_inside(s, "fluid block");

    /* The same block with the classic field (support balls, sum K - T): its own bound. */
    s->field = CORE_FIELD_CLASSIC;
    s->threshold = 2.0f;
    check_culling(r, s, &c, "fluid block classic", 1);
    check_culled_inside(s, "fluid block classic");

    /* A dam-break-like lattice: the simulator's spacing to support ratio (R = 2.8 h) and
     * T = 0.4, where the bounded field deep inside is ~0.47 (a thin margin; the shared-cell
     * proof of rc_cull.c). Culling must prove a real share and change no pixel, and every
     * culled ball must be inside at its sample points. */
    core_nodeset_clear(s);
    s->threshold = 0.4f;
    s->field = CORE_FIELD_BOUNDED;
    rct_state = 31;
    for (int k = 0; k < 10; k++)
        for (int j = 0; j < 8; j++)
            for (int i = 0; i < 14; i++) {
                const double h = 0.05;
                double x = (i - 6.5) * h + (rct_rand() - 0.5) * 0.4 * h;
                double y = (j - 3.5) * h + (rct_rand() - 0.5) * 0.4 * h;
                double z = (k - 4.5) * h + (rct_rand() - 0.5) * 0.4 * h;
                core_nodeset_add(s, (float)x, (float)y, (float)z, (float)(2.8 * h), 1.0f,
                                 (float)rct_rand());
            }
    rct_camera(&c, s, 160, 120);
    check_culling(r, s, &c, "dam-break-like lattice", 1);
    uint32_t lattice_culled = check_culled_inside(s, "dam-break-like lattice");
    check_culling_async(r, s, &c, "dam-break-like lattice");
    CHECK(lattice_culled * 5 >= s->count,
          "dam-break-like lattice: the proof should cull at least 1 in 5 boxes at this margin, "
          "got %u of %u",
          lattice_culled, s->count);

    /* A simulator frame (dam break, ~1k particles), where the tree has it. */
    const char *src = getenv("BLOBCAST_SRC");
    char err[256];
    char path[1024];
    snprintf(path, sizeof path, "%s/bench/scenes/dambreak1k.csv", src ? src : ".");
    if (core_nodeset_load_nodes(s, path, -1.0f, -1.0f, err, sizeof err) == 0) {
        rct_camera(&c, s, 160, 120);
        run_scene(r, s, &c, "dambreak 1k", 0);
        check_culling(r, s, &c, "dambreak 1k", 0);
    } else {
        printf("dambreak 1k: not run (%s)\n", err);
    }

    /* Small nodes deep inside a large one: their balls are provably interior. */
    core_nodeset_clear(s);
    s->threshold = 0.3f;
    core_nodeset_add(s, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 0.0f);
    rct_state = 5;
    for (int i = 0; i < 40; i++)
        core_nodeset_add(s, (float)(rct_rand() - 0.5) * 0.9f, (float)(rct_rand() - 0.5) * 0.9f,
                         (float)(rct_rand() - 0.5) * 0.9f, 0.25f, 1.0f, 1.0f);
    rct_camera(&c, s, 128, 128);
    run_scene(r, s, &c, "big node with 40 inner", 0);
    check_culling(r, s, &c, "big node with 40 inner", 1);
    check_culled_inside(s, "big node with 40 inner");

    core_nodeset_destroy(s);
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_rc_cpuref");
}
