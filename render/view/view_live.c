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
 * The limits are the benchmark's (bench_raycast.c: --brute-max 1000, --approx-max 20000).
 */
#include "view.h"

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
    return cur; /* not reached: exact has no limit */
}
