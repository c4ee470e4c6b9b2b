/* test_rc_nosplit: the solver variant without the split segments' code (rc_solve.glsl,
 * RC_SPLIT 0), which rc_render picks when no term list of the frame is longer than the
 * shader's arrays (128 terms, or 256 with the longer arrays), gives the same pixels, bit for
 * bit, as the variant with it (rc_set_split_always), and is picked only where it is exact.
 * Scenes, small so that CI runs them in seconds:
 *   - the poster's cluster (100 nodes, lists up to ~50): every path, the water look (its
 *     exit cast too), Newton, brute force (one list of all 100 nodes), with and without
 *     kernel matrices: variant 1 (128 terms);
 *   - the dam-break 1k frame (lists up to ~150): variant 2 (256 terms), tiles and water;
 *   - clumps of 120 and 200 nodes whose supports all cover each other: every segment keeps
 *     its whole list, so the arrays fill to 120 of 128 and 200 of 256 (variants 1 and 2);
 *   - a dense block (supports of 6 spacings, lists of ~600): never a short variant (its
 *     segments overflow 128 terms, test_rc_overflow), and the split variant's image.
 * Each pair is compared on colour, t, normal and (water) the exit target, every byte. */
#include "aniso_test_util.h"
#include "check.h"
#include "rc_test_util.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng = 0x6E6F73706C6974ull;

typedef struct shot {
    uint8_t *rgba;
    float *depth, *normal, *exit;
    rc_stats st;
    int rc;
} shot;

static void shot_take(rc_renderer *r, const core_nodeset *s, const core_camera *c, const rc_opts *o,
                      int split_always, shot *out)
{
    size_t np = (size_t)c->width * c->height;
    memset(out, 0, sizeof *out);
    out->rgba = xmalloc_array(np, 4);
    out->depth = xmalloc_array(np, sizeof *out->depth);
    out->normal = xmalloc_array(np * 3, sizeof *out->normal);
    out->exit = xcalloc(np, sizeof *out->exit);
    rc_set_split_always(r, split_always);
    out->rc = rc_render(r, s, c, o, &out->st);
    if (out->rc == 0)
        out->rc = rc_read(r, out->rgba, out->depth, out->normal, NULL);
    if (out->rc == 0 && o->shading == RC_SHADE_WATER)
        out->rc = rc_read_exit(r, out->exit);
    rc_set_split_always(r, 0);
}

static void shot_free(shot *s)
{
    free(s->rgba);
    free(s->depth);
    free(s->normal);
    free(s->exit);
}

/* The pixels where a and b (n items of size each) differ. */
static size_t differ(const void *a, const void *b, size_t n, size_t size)
{
    size_t d = 0;
    for (size_t i = 0; i < n; i++)
        d += memcmp((const char *)a + i * size, (const char *)b + i * size, size) != 0;
    return d;
}

/* Renders with options o both ways; the default must run variant want (0: the split one). */
static void pair(rc_renderer *r, const core_nodeset *s, const core_camera *c, const rc_opts *o,
                 const char *name, int want)
{
    shot a, b;
    shot_take(r, s, c, o, 0, &a);
    shot_take(r, s, c, o, 1, &b);
    CHECK(a.rc == 0 && b.rc == 0, "%s: render expected 0 twice, got %d and %d (%s)", name, a.rc,
          b.rc, rc_renderer_error(r));
    size_t np = (size_t)c->width * c->height, hits = 0;
    for (size_t i = 0; i < np; i++)
        hits += b.depth[i] > 0.0f;
    size_t dc = differ(a.rgba, b.rgba, np, 4), dt = differ(a.depth, b.depth, np, 4),
           dn = differ(a.normal, b.normal, np, 12), de = differ(a.exit, b.exit, np, 4);
    printf("%-26s list_max %u, variant %d (split always: %d); %zu hits; pixels that differ: "
           "colour %zu, t %zu, normal %zu, exit %zu; unproven %llu / %llu\n",
           name, a.st.list_max, a.st.no_split, b.st.no_split, hits, dc, dt, dn, de,
           (unsigned long long)a.st.unproven, (unsigned long long)b.st.unproven);
    CHECK(a.st.no_split == want, "%s: expected solver variant %d (list_max %u), got %d", name, want,
          a.st.list_max, a.st.no_split);
    CHECK(b.st.no_split == 0, "%s: rc_set_split_always should run variant 0, ran %d", name,
          b.st.no_split);
    CHECK(hits > 0, "%s: the scene should be hit", name);
    CHECK(dc == 0 && dt == 0 && dn == 0 && de == 0,
          "%s: expected the same pixels both ways, %zu colour, %zu t, %zu normal, %zu exit "
          "differ",
          name, dc, dt, dn, de);
    CHECK(a.st.unproven == b.st.unproven && a.st.loop_capped == b.st.loop_capped,
          "%s: expected the same unproven / capped counts, got %llu / %llu and %llu / %llu", name,
          (unsigned long long)a.st.unproven, (unsigned long long)a.st.loop_capped,
          (unsigned long long)b.st.unproven, (unsigned long long)b.st.loop_capped);
    shot_free(&a);
    shot_free(&b);
}

/* n nodes in a ball of radius 0.1, supports of radius 1: every list holds every node. */
static void clump(core_nodeset *s, uint32_t n)
{
    rct_poster(s, n, 777);
    for (uint32_t i = 0; i < n; i++) {
        s->nodes[i].x *= 0.1f;
        s->nodes[i].y *= 0.1f;
        s->nodes[i].z *= 0.1f;
        s->nodes[i].r = 1.0f;
    }
    core_nodeset_update_bounds(s);
}

static rc_opts opts(int path, rc_shading shading, rc_solver solver)
{
    rc_opts o = rc_opts_default();
    o.pixel_lists = path;
    o.shading = shading;
    o.solver = solver;
    return o;
}

/* The paths and looks a scene is checked on. */
static void run(rc_renderer *r, const core_nodeset *s, const core_camera *c, const char *name,
                int want, int all)
{
    char n[96];
    rc_opts o = opts(RC_PATH_TILES, RC_SHADE_GLOSSY, RC_SOLVER_SAFE);
    snprintf(n, sizeof n, "%s tiles", name);
    pair(r, s, c, &o, n, want);
    o = opts(RC_PATH_TILES, RC_SHADE_WATER, RC_SOLVER_SAFE);
    snprintf(n, sizeof n, "%s tiles water", name);
    pair(r, s, c, &o, n, want);
    if (!all)
        return;
    o = opts(RC_PATH_LINKED, RC_SHADE_WATER, RC_SOLVER_SAFE);
    snprintf(n, sizeof n, "%s linked water", name);
    pair(r, s, c, &o, n, want);
    o = opts(RC_PATH_BOXES, RC_SHADE_WATER, RC_SOLVER_SAFE);
    snprintf(n, sizeof n, "%s boxes water", name);
    pair(r, s, c, &o, n, want);
    o = opts(RC_PATH_TILES, RC_SHADE_GLOSSY, RC_SOLVER_NEWTON);
    snprintf(n, sizeof n, "%s tiles newton", name);
    pair(r, s, c, &o, n, want);
    /* brute force reads every node as one list: 100 here, so the short variant too */
    o = opts(RC_PATH_BOXES, RC_SHADE_GLOSSY, RC_SOLVER_SAFE);
    o.sum = RC_SUM_BRUTE;
    snprintf(n, sizeof n, "%s brute", name);
    pair(r, s, c, &o, n, want);
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 64, 64);
    if (!r)
        return test_finish("test_rc_nosplit");
    core_nodeset *s = core_nodeset_create();
    core_camera c;

    rct_poster(s, 100, 12345);
    rct_camera(&c, s, 128, 128);
    run(r, s, &c, "poster", 1, 1);
    aniso_give_kernels(&rng, s, 8.0);
    run(r, s, &c, "poster aniso", 1, 1);

    const char *src = getenv("BLOBCAST_SRC");
    char err[256], path[1024];
    snprintf(path, sizeof path, "%s/bench/scenes/dambreak1k.csv", src ? src : ".");
    if (core_nodeset_load_nodes(s, path, -1.0f, -1.0f, err, sizeof err) == 0) {
        rct_camera(&c, s, 96, 72);
        run(r, s, &c, "dambreak 1k", 2, 0);
    } else {
        CHECK(0, "dambreak 1k: %s", err);
    }

    /* clumps whose every support covers every ball: each segment keeps its whole list, so
     * the arrays are filled to the list's length (120 of 128; 200 of 256) */
    clump(s, 120);
    rct_camera(&c, s, 64, 64);
    run(r, s, &c, "clump 120", 1, 0);
    clump(s, 200);
    run(r, s, &c, "clump 200", 2, 0);

    /* test_rc_overflow's dense block: lists of hundreds, segments that overflow 128 terms */
    rct_block(s, 12, 10, 10, 0.05, 7);
    for (uint32_t i = 0; i < s->count; i++)
        s->nodes[i].r = (float)(6 * 0.05);
    core_nodeset_update_bounds(s);
    rct_camera(&c, s, 48, 36);
    rc_opts o = opts(RC_PATH_TILES, RC_SHADE_GLOSSY, RC_SOLVER_SAFE);
    pair(r, s, &c, &o, "dense block 1200 tiles", 0);

    core_nodeset_destroy(s);
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_rc_nosplit");
}
