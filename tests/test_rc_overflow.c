/* test_rc_overflow: segments that keep more terms than the shader's arrays hold (RC_MAXT,
 * render/raycast/rc_shader.h) are solved in pieces (rc_segment.glsl's solve_split) and stay
 * exact: GL against the CPU reference in double, the issue's limits (depth RMS <= 1e-5 R,
 * unambiguous coverage mismatch <= 0.01 %), on the brute-force pass and on the three paths.
 * Scenes, 160x120 or smaller so that CI runs them in seconds:
 *   - the dam-break 1k frame with random kernels (kappa <= 4): the brute-force pass's
 *     segments span the scene, 54 of them overflow; before the pieces it missed 72-88
 *     pixels (0.37-0.46 %);
 *   - a dense block (1200 nodes, support radius 6 lattice spacings, random kernels up to
 *     kappa 16): segments of the default path (tiles) and the other two overflow;
 *   - the 960-node block with random kernels, kappa <= 16, on the brute-force pass: 187
 *     segments overflow; before, 245-273 px off; with the pieces alone still 40 px, where
 *     llvmpipe's cap of 65535 loop iterations per invocation group cut the searches
 *     (docs/raycast-aniso.md, "More terms than the arrays hold"), until the brute pass's
 *     term loops went four terms to an iteration.
 * Every pass must report no unproven solve and no invocation at the driver's loop cap
 * (rc_stats.unproven, .loop_capped), and the scenes must overflow (rc_stats.split_segments
 * > 0) on the passes named, or the test proves nothing. */
#include "aniso_test_util.h"
#include "check.h"
#include "metrics.h"
#include "rc_test_util.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define COVERAGE_PCT 0.01 /* % of pixels, unambiguous in the reference */
#define DEPTH_RMS 1e-5    /* R */

static uint64_t rng = 0x6F766572666C6F77ull;

static const char *path_name(int p)
{
    return p == RC_PATH_TILES ? "tiles" : (p == RC_PATH_LINKED ? "linked" : "boxes");
}

/* Every node gets a random kernel of condition number up to kappa (test_rc_aniso's). */
static void give_kernels(core_nodeset *s, double kappa)
{
    aniso_give_kernels(&rng, s, kappa);
}

enum { HOLD = 1, MUST_SPLIT = 2 };

/* GL (path, sum) against ref; flags: HOLD the limits, MUST_SPLIT (some segment overflowed). */
static void compare(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                    const core_cpuref_image *ref, int path, rc_sum sum, const char *name, int flags)
{
    rc_opts o = rc_opts_default();
    o.sum = sum;
    o.pixel_lists = path;
    float *depth, *normal;
    uint8_t *mask;
    rc_stats st;
    core_metrics m;
    memset(&m, 0, sizeof m);
    memset(&st, 0, sizeof st);
    const char *pn = sum == RC_SUM_BRUTE ? "brute" : path_name(path);
    int rc = rct_render_read(r, s, c, &o, &st, &depth, &normal, &mask);
    CHECK(rc == 0, "%s (%s): render expected 0, got %d (%s)", name, pn, rc, rc_renderer_error(r));
    if (rc == 0)
        rc = core_metrics_compare(ref, mask, depth, normal, ref->r_min, &m);
    CHECK(rc == 0, "%s (%s): metrics expected 0, got %d", name, pn, rc);
    printf("%-22s %-6s: coverage %.4f %% (%llu px unambiguous), depth rms %.2e max %.2e R; "
           "segments %llu, split %llu (%llu gathers), unproven %llu, at the loop cap %llu\n",
           name, pn, m.mismatch_unamb_pct, (unsigned long long)m.mismatch_unamb, m.depth_rms,
           m.depth_max, (unsigned long long)st.fragments, (unsigned long long)st.split_segments,
           (unsigned long long)st.split_gathers, (unsigned long long)st.unproven,
           (unsigned long long)st.loop_capped);
    if (flags & MUST_SPLIT)
        CHECK(st.split_segments > 0,
              "%s (%s): the scene should overflow the term arrays on this pass, no segment did",
              name, pn);
    if (flags & HOLD) {
        CHECK(st.unproven == 0 && st.loop_capped == 0,
              "%s (%s): expected every solve proven, got %llu unproven, %llu at the loop cap", name,
              pn, (unsigned long long)st.unproven, (unsigned long long)st.loop_capped);
        CHECK(m.mismatch_unamb_pct <= COVERAGE_PCT,
              "%s (%s): unambiguous coverage mismatch expected <= %g %%, got %.4f %% (%llu px)",
              name, pn, COVERAGE_PCT, m.mismatch_unamb_pct, (unsigned long long)m.mismatch_unamb);
        CHECK(m.depth_rms <= DEPTH_RMS, "%s (%s): depth RMS expected <= %g R, got %.3g R", name, pn,
              DEPTH_RMS, m.depth_rms);
    }
    CHECK(m.nan_pixels == 0, "%s (%s): expected no NaN/Inf pixels, got %llu", name, pn,
          (unsigned long long)m.nan_pixels);
    free(depth);
    free(normal);
    free(mask);
}

/* The reference, then the three paths with path_flags and the brute-force pass with
 * brute_flags (0: not run). */
static void run(rc_renderer *r, const core_nodeset *s, const core_camera *c, const char *name,
                int path_flags, int brute_flags)
{
    core_cpuref_image *ref = core_cpuref_image_create();
    int rc = core_cpuref_render(s, c, NULL, ref);
    CHECK(rc == 0, "%s: cpuref expected 0, got %d", name, rc);
    printf("%s: %u nodes, %dx%d, reference hits %lu, ambiguous %lu\n", name, s->count, c->width,
           c->height, (unsigned long)ref->hits, (unsigned long)ref->ambiguous_count);
    CHECK(ref->hits > 0, "%s: the reference should hit", name);
    compare(r, s, c, ref, RC_PATH_TILES, RC_SUM_EXACT, name, path_flags);
    compare(r, s, c, ref, RC_PATH_LINKED, RC_SUM_EXACT, name, path_flags);
    compare(r, s, c, ref, RC_PATH_BOXES, RC_SUM_EXACT, name, path_flags);
    if (brute_flags)
        compare(r, s, c, ref, RC_PATH_BOXES, RC_SUM_BRUTE, name, brute_flags);
    core_cpuref_image_destroy(ref);
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 64, 64);
    if (!r)
        return test_finish("test_rc_overflow");
    core_nodeset *s = core_nodeset_create();
    core_camera c;

    const char *src = getenv("BLOBCAST_SRC");
    char err[256], path[1024];
    snprintf(path, sizeof path, "%s/bench/scenes/dambreak1k.csv", src ? src : ".");
    if (core_nodeset_load_nodes(s, path, -1.0f, -1.0f, err, sizeof err) == 0) {
        give_kernels(s, 4.0);
        rct_camera(&c, s, 160, 120);
        run(r, s, &c, "dambreak 1k aniso", HOLD, HOLD | MUST_SPLIT);
    } else {
        CHECK(0, "dambreak 1k: %s", err);
    }

    /* supports of 6 spacings: a ball's segment meets ~1000 of them along a tile's rays */
    rct_block(s, 12, 10, 10, 0.05, 7);
    for (uint32_t i = 0; i < s->count; i++)
        s->nodes[i].r = (float)(6 * 0.05);
    give_kernels(s, 16.0);
    rct_camera(&c, s, 96, 72);
    run(r, s, &c, "dense block 1200 aniso", HOLD | MUST_SPLIT, 0);

    rct_block(s, 12, 8, 10, 0.05, 99);
    give_kernels(s, 16.0);
    rct_camera(&c, s, 160, 120);
    run(r, s, &c, "fluid block 960 aniso", HOLD, HOLD | MUST_SPLIT);

    core_nodeset_destroy(s);
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_rc_overflow");
}
