/* view_live.c: what a window allows itself, so that no key blocks it.
 *
 * A window must answer within ~100 ms whatever the user presses. Rendering is cut into
 * chunks of ~40 ms (rc_set_poll), and interior culling proves on a thread of its own
 * (rc_set_cull_async), but two of the sums cost far more than a chunk before a pixel is
 * drawn or per band of rows: brute force sums every node for every segment (its cost grows
 * with the square of the node count: the poster's 100 nodes take ~0.4 s a frame at 512x512)
 * and knn builds its lists and the ambient grid on the CPU. Cycling with M on a 10k-node
 * fluid froze the window for over 30 s. So M skips a sum beyond its node limit and says why
 * once; --sum on the command line still chooses any sum (a one-off picture may be slow).
 * The limits come from a frame's cost. Brute force is nodes x pixels: the poster's 100 nodes
 * take 290-410 ms at 512x512 quiet (bench/results/), so 250 nodes fit the frame budget at a
 * quarter of the side. Knn and ambient cost 4-20x exact on the 10k sheet (iso kernels,
 * 640x480, loaded: knn 39-43 s, ambient 5.6-5.8 s, exact 1.6-2.6 s a frame, and knn's CPU
 * preparation, which no chunk divides, 765 ms), so they stop at 2000 nodes, a fifth of that.
 * (The first limits were the benchmark's --brute-max 1000 and --approx-max 20000: a 1000-node
 * brute frame took 29-34 s, and knn on the 10k dam break 40 s.)
 * Every sum takes anisotropic kernels (knn and the ambient grid draw them since issue 19's
 * files work; before, they refused them and M skipped them on a simulator's frame).
 */
#include "view.h"

#include <math.h>
#include <stdio.h>

static const char *const sum_names[] = {"exact", "knn", "ambient", "brute"};

uint32_t view_sum_limit(rc_sum s)
{
    switch (s) {
    case RC_SUM_BRUTE:
        return VIEW_BRUTE_MAX_NODES;
    case RC_SUM_KNN:
    case RC_SUM_AMBIENT:
        return VIEW_APPROX_MAX_NODES;
    default:
        return UINT32_MAX;
    }
}

rc_sum view_sum_next(rc_sum cur, uint32_t nodes, char *note, size_t cap)
{
    if (cap)
        note[0] = '\0';
    size_t used = 0;
    for (int step = 1; step <= 4; step++) {
        rc_sum s = (rc_sum)(((int)cur + step) % 4);
        if (nodes <= view_sum_limit(s))
            return s;
        if (used < cap) {
            int w = snprintf(note + used, cap - used, "%s%s skipped (%u nodes, more than its %u)",
                             used ? "; " : "", sum_names[s], nodes, view_sum_limit(s));
            used += w > 0 ? (size_t)w : 0;
        }
    }
    return cur; /* not reached: exact has no limit and takes any kernel */
}

const char *view_field_name(core_field f)
{
    return f == CORE_FIELD_CLASSIC ? "classic" : "bounded";
}

const char *view_solver_name(rc_solver s)
{
    return s == RC_SOLVER_NEWTON ? "newton" : "safe";
}

const char *view_sum_name(rc_sum s)
{
    return (unsigned)s < 4 ? sum_names[s] : "?";
}

const char *view_shading_name(rc_shading s)
{
    static const char *const n[RC_SHADE_COUNT] = {"glossy", "flat", "attr", "normal", "water"};
    return (unsigned)s < RC_SHADE_COUNT ? n[s] : "?";
}

/* The frame budget (view.h). A window on a live ring gets a new frame every few hundred
 * ms of the ray caster's time at full size on two shared cores (docs/viewer.md), so it
 * casts fewer pixels and stretches them: the picture stays live and the window answers.
 * A headless --ring run given --frame-budget casts the same way and writes each file at
 * the size cast (view_run.c), never stretched: a small file is an exact small picture.
 * Once the frames stop (paused, the producer gone, a static file) view_run casts one
 * frame at full size. The steps of 1/16 keep the render targets from being remade for
 * every small change of the frame time. */
double view_budget_scale(double scale, double last_ms, double budget_ms)
{
    if (!(budget_ms > 0.0))
        return 1.0;
    if (!(scale >= VIEW_SCALE_MIN && scale <= 1.0))
        scale = 1.0;
    if (!(last_ms > 0.0) || (last_ms <= budget_ms && last_ms >= 0.5 * budget_ms))
        return scale;
    /* aim at 0.8 x the budget: the time is not all per pixel */
    double want = scale * sqrt(0.8 * budget_ms / last_ms);
    want = floor(want * 16.0) / 16.0;
    return want < VIEW_SCALE_MIN ? VIEW_SCALE_MIN : want > 1.0 ? 1.0 : want;
}

int view_scaled_side(int n, double scale)
{
    int m = (int)lround(n * scale);
    return m < 8 ? (n < 8 ? n : 8) : m > n ? n : m;
}

double view_budget_first(int budgeted, double budget_ms)
{
    /* no frame time is known yet: half the side, and the first picture comes sooner */
    return budgeted && budget_ms > 0.0 ? 0.5 : 1.0;
}

int view_budget_sharpen(double drawn_scale, int paused, int ended, double idle_s)
{
    /* the frames stopped: paused, ended, a static file or the producer gone for a second */
    return drawn_scale < 1.0 && (paused || ended || idle_s >= 1.0);
}
