/* list_budget.c: what a frame's exact term lists will hold, known before they are built.
 *
 * The ray caster's exact lists (render/raycast/rc_lists.c) hold, for every node i, every
 * node j whose support reaches i's ball: |p_j - p_i| < b_i + R_j. Their total grows with the
 * square of the local density (n coincident nodes make n^2 entries: 20 000 of them 1.6 GB),
 * so a frame's node count alone does not bound their memory; this counts them first.
 *
 * A uniform grid with cells of side at least h = max b + max R: every pair that counts lies
 * in the same or adjacent cells. The sum over cells of its count times the counts of the 27
 * cells around it is an upper bound, in O(n + cells); when it fits the limit, so do the
 * lists. Otherwise the pairs are counted, cell pair by cell pair, until the count passes the
 * limit: the work is at most the limit's distance tests plus the candidates rejected, never
 * the whole square. The test has the lists' slack (a relative 1e-4, wider than theirs), so
 * the count is never below theirs. A stop flag is read every 2^16 tests.
 */
#include "nodeset.h"

#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define LB_CELLS_PER_NODE 2.0 /* the grid has at most 2n + 8 cells, as the lists' */

static int lb_cell(double q, int dim)
{
    if (!(q >= 0.0))
        return 0;
    return q >= dim ? dim - 1 : (int)q;
}

int core_nodeset_list_entries(const core_nodeset *s, uint64_t limit,
                              const volatile sig_atomic_t *stop, uint64_t *entries)
{
    uint32_t n = s->count;
    *entries = 0;
    if (n == 0)
        return 0;
    float *ball = xmalloc_array(n, sizeof *ball);
    double lo[3], hi[3], h = 0.0;
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = (&s->nodes[0].x)[k];
    double bmax = 0.0, rmax = 0.0;
    for (uint32_t i = 0; i < n; i++) {
        const core_node *p = &s->nodes[i];
        ball[i] = (float)core_node_ball_radius(s, p);
        bmax = ball[i] > bmax ? ball[i] : bmax;
        rmax = p->r > rmax ? p->r : rmax;
        for (int k = 0; k < 3; k++) {
            double v = (&p->x)[k];
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
    }
    h = (bmax + rmax) * (1.0 + 1e-4);
    /* the grid: side h, grown until it has at most 2n + 8 cells; one cell when the extent
     * or the reach is not finite */
    int dim[3] = {1, 1, 1};
    double side = h;
    for (int it = 0; isfinite(side) && side > 0.0 && it < 64; it++, side *= 2.0) {
        double cells = 1.0;
        for (int k = 0; k < 3; k++) {
            double q = (hi[k] - lo[k]) / side;
            dim[k] = !(q < 1024.0) ? 1024 : (int)q + 1;
            cells *= dim[k];
        }
        if (cells <= LB_CELLS_PER_NODE * n + 8.0)
            break;
        dim[0] = dim[1] = dim[2] = 1;
    }
    if (!(isfinite(side) && side > 0.0))
        side = 1.0;
    size_t ncell = (size_t)dim[0] * dim[1] * dim[2];
    uint32_t *start = xcalloc(ncell + 2, sizeof *start);
    uint32_t *cell = xmalloc_array(n, sizeof *cell), *sorted = xmalloc_array(n, sizeof *sorted);
    for (uint32_t i = 0; i < n; i++) {
        size_t c = 0;
        for (int k = 2; k >= 0; k--)
            c = c * dim[k] + lb_cell(((&s->nodes[i].x)[k] - lo[k]) / side, dim[k]);
        cell[i] = (uint32_t)c;
        start[c + 2]++;
    }
    for (size_t c = 0; c < ncell; c++)
        start[c + 2] += start[c + 1];
    for (uint32_t i = 0; i < n; i++)
        sorted[start[cell[i] + 1]++] = i; /* start[c] is now cell c's first */

    /* the bound: each cell's count times its neighbourhood's */
    double bound = 0.0;
    for (size_t c = 0; c < ncell; c++) {
        uint32_t m = start[c + 1] - start[c];
        if (!m)
            continue;
        int x = (int)(c % dim[0]), y = (int)(c / dim[0] % dim[1]), z = (int)(c / dim[0] / dim[1]);
        uint64_t around = 0;
        for (int dz = -1; dz <= 1; dz++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int X = x + dx, Y = y + dy, Z = z + dz;
                    if (X < 0 || Y < 0 || Z < 0 || X >= dim[0] || Y >= dim[1] || Z >= dim[2])
                        continue;
                    size_t d = ((size_t)Z * dim[1] + Y) * dim[0] + X;
                    around += start[d + 1] - start[d];
                }
        bound += (double)m * (double)around;
    }
    int rc = 0;
    if (bound <= (double)limit) {
        *entries = (uint64_t)bound;
    } else {
        /* count, up to the limit */
        uint64_t count = 0, tests = 0, next_poll = 1u << 16;
        for (size_t c = 0; c < ncell && !rc; c++) {
            if (start[c + 1] == start[c])
                continue;
            int x = (int)(c % dim[0]), y = (int)(c / dim[0] % dim[1]),
                z = (int)(c / dim[0] / dim[1]);
            for (uint32_t a = start[c]; a < start[c + 1] && !rc; a++) {
                const core_node *pi = &s->nodes[sorted[a]];
                double bi = ball[sorted[a]];
                for (int dz = -1; dz <= 1 && !rc; dz++)
                    for (int dy = -1; dy <= 1 && !rc; dy++)
                        for (int dx = -1; dx <= 1; dx++) {
                            int X = x + dx, Y = y + dy, Z = z + dz;
                            if (X < 0 || Y < 0 || Z < 0 || X >= dim[0] || Y >= dim[1] ||
                                Z >= dim[2])
                                continue;
                            size_t d = ((size_t)Z * dim[1] + Y) * dim[0] + X;
                            for (uint32_t b = start[d]; b < start[d + 1]; b++) {
                                const core_node *pj = &s->nodes[sorted[b]];
                                double ex = (double)pj->x - pi->x, ey = (double)pj->y - pi->y,
                                       ez = (double)pj->z - pi->z;
                                double reach = (bi + pj->r) * (1.0 + 1e-4);
                                count += ex * ex + ey * ey + ez * ez < reach * reach;
                            }
                            tests += start[d + 1] - start[d];
                            if (count > limit)
                                rc = 1;
                            if (!rc && tests >= next_poll) {
                                next_poll = tests + (1u << 16);
                                if (stop && *stop)
                                    rc = -ECANCELED;
                            }
                            if (rc)
                                break;
                        }
            }
        }
        *entries = count;
    }
    free(sorted);
    free(cell);
    free(start);
    free(ball);
    return rc;
}
