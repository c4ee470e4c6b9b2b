/* test_rc_tile_clear.c: the screen tiles' frames without a full-screen clear of t and the
 * normal (render/raycast/rc_tile_clear.c) leave the same bytes as a frame that clears.
 *
 * One renderer draws a sequence of frames in which the fluid moves across the screen (its
 * old tiles go stale), jumps away, is drawn by the linked lists and the boxes between tile frames
 * (they clear and write the targets themselves, so the record must be forgotten), goes off the
 * screen, comes back, and fills a close-up that it then leaves; at two tile sizes and two picture
 * sizes. After every frame the colour, t (depth), normal and mask read back must equal those of the
 * same frame drawn right after rc_tile_clear_forget (a full clear), bit for bit, in glossy and in
 * water. The sequence must have zeroed stale tiles without a clear at least once
 * (rc_stats.tn_cleared, tiles_zeroed), and a close-up whose fluid leaves every tile must clear.
 */
#include "check.h"
#include "gl.h"
#include "rc_renderer.h"
#include "rc_test_util.h"

typedef struct shot {
    uint8_t *rgba, *mask;
    float *depth, *normal;
} shot;

static void shot_take(rc_renderer *r, int w, int h, shot *s)
{
    size_t np = (size_t)w * h;
    s->rgba = xmalloc_array(np, 4);
    s->mask = xmalloc_array(np, 1);
    s->depth = xmalloc_array(np, sizeof *s->depth);
    s->normal = xmalloc_array(np * 3, sizeof *s->normal);
    int rc = rc_read(r, s->rgba, s->depth, s->normal, s->mask);
    CHECK(rc == 0, "rc_read: %d", rc);
}

static void shot_free(shot *s)
{
    free(s->rgba), free(s->mask), free(s->depth), free(s->normal);
}

/* Pixels whose colour, t, normal or mask differ between a and b. */
static long shot_diff(const shot *a, const shot *b, int w, int h)
{
    long n = 0;
    for (size_t i = 0; i < (size_t)w * h; i++)
        n += memcmp(a->rgba + 4 * i, b->rgba + 4 * i, 4) || a->mask[i] != b->mask[i] ||
             memcmp(a->depth + i, b->depth + i, sizeof *a->depth) ||
             memcmp(a->normal + 3 * i, b->normal + 3 * i, 3 * sizeof *a->normal);
    return n;
}

typedef struct tally {
    int zeroed, cleared; /* frames after the first that zeroed stale tiles, that cleared */
} tally;

/* Frame s (shifted by dx along x) on path `path` with the renderer's state as it is, then
 * the same frame again, on the tiles after rc_tile_clear_forget; the two must read back the
 * same. */
static void check_frame(rc_renderer *r, core_nodeset *s, const core_camera *c, float dx, int path,
                        int tile, rc_shading sh, const char *what, tally *t)
{
    for (uint32_t i = 0; i < s->count; i++)
        s->nodes[i].x += dx;
    core_nodeset_update_bounds(s);
    rc_opts o = rc_opts_default();
    o.shading = sh;
    o.pixel_lists = path;
    o.tile_size = tile;
    rc_stats st;
    shot got, want;
    int rc0 = rc_render(r, s, c, &o, &st);
    shot_take(r, c->width, c->height, &got);
    int cleared = st.tn_cleared;
    uint32_t zeroed = st.tiles_zeroed;
    /* off the tiles the path clears itself, and the next tile frame must see the record
     * as this frame left it, so only the tiles' reference forgets */
    if (path == RC_PATH_TILES)
        rc_tile_clear_forget(r);
    int rc1 = rc_render(r, s, c, &o, &st);
    shot_take(r, c->width, c->height, &want);
    CHECK(rc0 == 0 && rc1 == 0, "%s: renders %d %d (%s)", what, rc0, rc1, rc_renderer_error(r));
    CHECK(st.tn_cleared == 1, "%s: a frame after rc_tile_clear_forget must clear (got %d)", what,
          st.tn_cleared);
    long diff = shot_diff(&got, &want, c->width, c->height);
    CHECK(diff == 0,
          "%s (%s, tiles of %d): %ld pixels differ from the frame drawn after a full clear "
          "(the first %s, %u stale tiles zeroed)",
          what, sh == RC_SHADE_WATER ? "water" : "glossy", tile, diff,
          cleared ? "cleared" : "did not clear", zeroed);
    if (path == RC_PATH_TILES) {
        t->zeroed += !cleared && zeroed > 0;
        t->cleared += cleared;
    }
    shot_free(&got);
    shot_free(&want);
    for (uint32_t i = 0; i < s->count; i++)
        s->nodes[i].x -= dx;
    core_nodeset_update_bounds(s);
}

/* The sequence on one camera and tile size; the camera frames a box three times as wide as
 * the fluid, so a shift of one fluid width moves it onto tiles it did not cover. */
static void check_sequence(rc_renderer *r, core_nodeset *s, int w, int h, int tile, rc_shading sh,
                           tally *t)
{
    float lo[3], hi[3], wx = s->bounds_max[0] - s->bounds_min[0];
    for (int k = 0; k < 3; k++) {
        lo[k] = s->bounds_min[k];
        hi[k] = s->bounds_max[k];
    }
    lo[0] -= wx;
    hi[0] += wx;
    core_camera c;
    rct_camera(&c, s, w, h);
    core_camera_frame_bounds(&c, lo, hi);
    const int T = RC_PATH_TILES;
    check_frame(r, s, &c, 0.0f, T, tile, sh, "the first frame", t);
    check_frame(r, s, &c, 0.0f, T, tile, sh, "the same frame again", t);
    check_frame(r, s, &c, 0.15f * wx, T, tile, sh, "the fluid moved a little", t);
    check_frame(r, s, &c, 0.5f * wx, T, tile, sh, "moved half its width", t);
    check_frame(r, s, &c, -wx, T, tile, sh, "jumped a width and a half back", t);
    check_frame(r, s, &c, 0.0f, RC_PATH_LINKED, tile, sh, "the linked lists", t);
    /* next to where they drew: their pixels lie outside this frame's tiles and the record's */
    check_frame(r, s, &c, wx, T, tile, sh, "tiles after the linked lists", t);
    check_frame(r, s, &c, 0.0f, RC_PATH_BOXES, tile, sh, "the boxes", t);
    check_frame(r, s, &c, -wx, T, tile, sh, "tiles after the boxes", t);
    check_frame(r, s, &c, 20.0f * wx, T, tile, sh, "the fluid off the screen", t);
    check_frame(r, s, &c, 0.2f * wx, T, tile, sh, "back on the screen", t);
    /* a close-up, where the fluid covers most tiles; then it leaves them all at once: more
     * stale tiles than the zeros are worth, so that frame must clear */
    core_camera near;
    rct_camera(&near, s, w, h);
    check_frame(r, s, &near, 0.0f, T, tile, sh, "a close-up", t);
    int cleared = t->cleared;
    check_frame(r, s, &near, 20.0f * wx, T, tile, sh, "the close-up's fluid gone", t);
    CHECK(t->cleared == cleared + 1,
          "the close-up's fluid gone (tiles of %d, %dx%d): every tile stale, but no clear", tile, w,
          h);
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 160, 120);
    if (r) {
        core_nodeset *s = core_nodeset_create();
        rct_block(s, 6, 5, 4, 0.1, 7);
        core_nodeset_update_bounds(s);
        tally t = {0, 0};
        for (int sh = 0; sh < 2; sh++) {
            rc_shading shade = sh ? RC_SHADE_WATER : RC_SHADE_GLOSSY;
            check_sequence(r, s, 160, 120, 8, shade, &t);
            /* another grid on the same targets, then other targets (not a tile multiple) */
            check_sequence(r, s, 160, 120, 16, shade, &t);
            check_sequence(r, s, 203, 141, 8, shade, &t);
        }
        CHECK(t.zeroed > 0, "no frame zeroed stale tiles without a clear (%d)", t.zeroed);
        printf("test_rc_tile_clear: %d frames zeroed stale tiles, %d cleared\n", t.zeroed,
               t.cleared);
        core_nodeset_destroy(s);
        rc_renderer_destroy(r);
    }
    glctx_destroy(ctx);
    return test_finish("test_rc_tile_clear");
}
