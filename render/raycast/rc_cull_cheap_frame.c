/* rc_cull_cheap_frame.c: the renderer's use of the cheap interior cull (rc_cull_cheap.h):
 * when it runs, on what, and what it leaves for the lists and the boxes.
 *
 * It runs before the exact lists of a new scene, on the node buffer as uploaded (r = the
 * support's bounding radius, rounded up) and each node's searched sphere: the ball for a
 * sphere, the widened iso-ellipsoid's bounding sphere (region x r) for a kernel matrix. The
 * culled nodes get the list {i} alone (rc_lists.skip) and no box (inside[], rc_order_boxes),
 * so the frame must cull whenever the lists are the cull's: rc_cheap_cull_wanted is part of
 * the scene's identity (a change rebuilds the lists). It is off when the eye lies in the
 * scene's box (the supports' bounds), with the interior proof of rc_cull.c (which needs full
 * lists; it proves nothing for kernel matrices, so there the cheap one may run), and for any
 * sum but the exact one (the knn lists are cut from the exact ones).
 *
 * When it pays (docs/raycast-cull-cheap.md): only the classic field, whose margins a cell of
 * the spacing proves; the bounded field's are too thin for this bound, so it stays off there.
 * By default it runs for the classic field from RC_CULL_CHEAP_MIN_NODES nodes, and rests after
 * a scene it culled little of. BLOBCAST_CULL_CHEAP, a measurement switch, forces it on (a
 * number: the cell side in units of the mean searched radius, RC_CULL_CHEAP_SIDE by default)
 * or off (0), for either field; BLOBCAST_CULL_CHEAP_LOG prints each run's counts.
 */
#include "rc_cull_cheap.h"
#include "rc_renderer.h"

#include "bc_clock.h"

#include <stdio.h>
#include <stdlib.h>

/* Scenes smaller than this are not culled by default (their lists cost little); and the new
 * scenes skipped after one that culled little. */
#define RC_CULL_CHEAP_MIN_NODES 262144
#define RC_CULL_CHEAP_REST 7

/* The switch: -1 unset, 0 off, else the side factor. */
static double cheap_switch(void)
{
    const char *e = getenv("BLOBCAST_CULL_CHEAP");
    if (!e || !*e)
        return -1.0;
    double v = atof(e);
    return v > 0.0 ? v : 0.0;
}

int rc_cheap_cull_wanted(const rc_renderer *r, const core_nodeset *s, const rc_opts *o)
{
    /* rc_cull.c's proof reads full lists; it proves nothing for kernel matrices */
    if (o->sum != RC_SUM_EXACT || (o->cull_interior && !(s->has_aniso && s->aniso)) || !s->count)
        return 0;
    int in_box = 1;
    for (int k = 0; k < 3; k++)
        in_box &= !(r->eye[k] < s->bounds_min[k] || r->eye[k] > s->bounds_max[k]);
    if (in_box)
        return 0;
    double sw = cheap_switch();
    if (sw >= 0.0)
        return sw > 0.0;
    return s->field == CORE_FIELD_CLASSIC && s->count >= RC_CULL_CHEAP_MIN_NODES;
}

void rc_cheap_cull_run(rc_renderer *r, const core_nodeset *s, const rc_opts *o)
{
    r->cheap_culled = 0;
    r->exact.skip = NULL;
    if (!rc_cheap_cull_wanted(r, s, o))
        return;
    if (r->cheap_rest > 0 && cheap_switch() < 0.0) { /* it culled little of late */
        r->cheap_rest--;
        return;
    }
    uint32_t n = s->count;
    float *search = (float *)r->tmp_cheap;
    if (r->cheap_cap < n) {
        free(r->tmp_cheap);
        r->tmp_cheap = malloc((size_t)n * sizeof(float));
        if (!r->tmp_cheap) {
            r->cheap_cap = 0;
            return;
        }
        r->cheap_cap = n;
        search = (float *)r->tmp_cheap;
    }
    for (uint32_t i = 0; i < n; i++) {
        double v = r->aniso ? (r->lists_region[i] >= 0.0f
                                   ? (double)r->lists_region[i] * r->nodes_gl[i].r * (1.0 + 1e-6)
                                   : 0.0)
                            : r->ball[i];
        search[i] = (float)v * (1.0f + 1e-6f);
    }
    double sw = cheap_switch();
    rc_cull_cheap_in in = {.nodes = r->nodes_gl,
                           .aniso = r->aniso ? s->aniso : NULL,
                           .search = search,
                           .n = n,
                           .threshold = s->threshold,
                           .field = s->field};
    if (sw > 0.0) {
        double m = 0.0;
        for (uint32_t i = 0; i < n; i++)
            m += search[i];
        in.side = sw * m / n;
    }
    rc_cull_cheap_info info;
    double c0 = bc_clock_ms(CLOCK_PROCESS_CPUTIME_ID);
    r->inside_count = rc_cull_cheap(&in, r->inside, &info);
    /* with a clip box, a ball that reaches a wall draws the surface on the wall (rc_order_boxes
     * gives it a box), so it needs its full list: it is never culled here */
    if (s->has_clip)
        for (uint32_t i = 0; i < n; i++)
            if (r->inside[i] &&
                rc_ball_meets_clip(s, &s->nodes[i],
                                   search[i] > r->ball[i] ? search[i] : r->ball[i])) {
                r->inside[i] = 0;
                r->inside_count--;
            }
    /* the count culled is the final one, after the wall guard; the guard's share is said */
    if (getenv("BLOBCAST_CULL_CHEAP_LOG"))
        fprintf(stderr,
                "cull_cheap: %u nodes, side %.4g, %llu cells, %llu proven, %u culled (%u kept "
                "for the walls), %.1f ms CPU\n",
                n, info.side, (unsigned long long)info.cells, (unsigned long long)info.proven,
                r->inside_count, info.culled - r->inside_count,
                bc_clock_ms(CLOCK_PROCESS_CPUTIME_ID) - c0);
    r->cheap_culled = 1;
    r->exact.skip = r->inside;
    /* a stream's frames are alike: one that culls under 1/16 of its nodes rests the cull for
     * the next RC_CULL_CHEAP_REST new scenes */
    r->cheap_rest = r->inside_count < n / 16 ? RC_CULL_CHEAP_REST : 0;
}

void rc_cheap_cull_log_lists(const rc_renderer *r)
{
    if (getenv("BLOBCAST_CULL_CHEAP_LOG"))
        fprintf(stderr, "cull_cheap: lists %zu entries for %u nodes (%s)\n", r->exact.entries,
                r->exact.nodes, r->cheap_culled ? "culled" : "not culled");
}
