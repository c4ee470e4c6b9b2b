/* rc_lists.c: the terms each box fragment sums (rc_internal.h).
 *
 * The exact sum at a point of node i's ball B(p_i, b_i) needs every node j whose support
 * reaches that ball: |p_j - p_i| < b_i + R_j. With h = max b + max R every such pair lies in
 * the same or adjacent cells of a uniform grid of cell h, so a counting sort of the nodes
 * into cells and a scan of the 27 cells around each node find all of them (docs/design.md 6: a
 * grid is ~5x cheaper than FLANN's exact kd-tree for these radius queries in 3-D, so no
 * FLANN here; the k-nearest lists are a truncation of the exact ones, which for k below the
 * list length are the k nearest whose supports touch the ball, the only ones that matter).
 * The grid has at most ~2n cells (a coarser cell only adds candidates, never loses one),
 * so radii from 1e-4 to 1e3 in one scene degrade to more candidates, not to failure.
 */
#include "rc_internal.h"

#include "xalloc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void rc_ball_radii(const rc_scene *s, float *ball)
{
    for (uint32_t i = 0; i < s->count; i++)
        ball[i] = (float)rc_node_ball_radius(s, &s->nodes[i]);
}

static void lists_push(rc_lists *l, uint32_t v)
{
    if (l->index_count == l->index_cap) {
        l->index_cap = l->index_cap ? l->index_cap * 2 : 1024;
        l->index = xrealloc_array(l->index, l->index_cap, sizeof *l->index);
    }
    l->index[l->index_count++] = v;
}

static void lists_reset(rc_lists *l, uint32_t n)
{
    l->range = xrealloc_array(l->range, (size_t)n * 2 + 2, sizeof *l->range);
    l->index_count = 0;
    l->nodes = n;
    l->max_count = 0;
}

void rc_lists_build(rc_lists *l, const rc_node *nodes, const float *ball, uint32_t n)
{
    lists_reset(l, n);
    if (n == 0)
        return;
    float lo[3], hi[3], bmax = 0.0f, rmax = 0.0f;
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = (&nodes[0].x)[k];
    for (uint32_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            float v = (&nodes[i].x)[k];
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
        bmax = ball[i] > bmax ? ball[i] : bmax;
        rmax = nodes[i].r > rmax ? nodes[i].r : rmax;
    }
    double h = (double)bmax + rmax;
    int dim[3];
    for (;;) {
        double cells = 1.0;
        for (int k = 0; k < 3; k++) {
            double e = (double)hi[k] - lo[k];
            dim[k] = h > 0 ? (int)fmin(floor(e / h) + 1.0, 1024.0) : 1;
            cells *= dim[k];
        }
        if (cells <= 2.0 * n + 8.0)
            break;
        h *= 1.26;
    }
    size_t ncell = (size_t)dim[0] * dim[1] * dim[2];
    uint32_t *start = xcalloc(ncell + 1, sizeof *start);
    uint32_t *cell_of = xmalloc_array(n, sizeof *cell_of);
    uint32_t *sorted = xmalloc_array(n, sizeof *sorted);
    int *cc = xmalloc_array((size_t)n * 3, sizeof *cc);
    for (uint32_t i = 0; i < n; i++) {
        size_t c = 0;
        for (int k = 2; k >= 0; k--) {
            int v = h > 0 ? (int)(((&nodes[i].x)[k] - lo[k]) / h) : 0;
            v = v < 0 ? 0 : (v >= dim[k] ? dim[k] - 1 : v);
            cc[i * 3 + k] = v;
            c = c * dim[k] + v;
        }
        cell_of[i] = (uint32_t)c;
        start[c + 1]++;
    }
    for (size_t c = 0; c < ncell; c++)
        start[c + 1] += start[c];
    uint32_t *fill = xmalloc_array(ncell, sizeof *fill);
    memcpy(fill, start, ncell * sizeof *fill);
    for (uint32_t i = 0; i < n; i++)
        sorted[fill[cell_of[i]]++] = i;
    free(fill);

    for (uint32_t i = 0; i < n; i++) {
        const rc_node *a = &nodes[i];
        uint32_t off = (uint32_t)l->index_count;
        for (int dz = -1; dz <= 1; dz++) {
            int z = cc[i * 3 + 2] + dz;
            if (z < 0 || z >= dim[2])
                continue;
            for (int dy = -1; dy <= 1; dy++) {
                int y = cc[i * 3 + 1] + dy;
                if (y < 0 || y >= dim[1])
                    continue;
                for (int dx = -1; dx <= 1; dx++) {
                    int x = cc[i * 3] + dx;
                    if (x < 0 || x >= dim[0])
                        continue;
                    size_t c = ((size_t)z * dim[1] + y) * dim[0] + x;
                    for (uint32_t m = start[c]; m < start[c + 1]; m++) {
                        uint32_t j = sorted[m];
                        const rc_node *b = &nodes[j];
                        double ex = (double)b->x - a->x, ey = (double)b->y - a->y,
                               ez = (double)b->z - a->z;
                        double reach = (double)ball[i] + b->r;
                        if (j == i || ex * ex + ey * ey + ez * ez < reach * reach)
                            lists_push(l, j);
                    }
                }
            }
        }
        uint32_t cnt = (uint32_t)l->index_count - off;
        l->range[2 * i] = off;
        l->range[2 * i + 1] = cnt;
        l->max_count = cnt > l->max_count ? cnt : l->max_count;
    }
    free(cc);
    free(sorted);
    free(cell_of);
    free(start);
}

typedef struct knn_item {
    double d2;
    uint32_t j;
} knn_item;

static int knn_cmp(const void *a, const void *b)
{
    const knn_item *x = a, *y = b;
    return x->d2 < y->d2 ? -1 : (x->d2 > y->d2 ? 1 : (x->j < y->j ? -1 : x->j > y->j));
}

void rc_lists_knn(rc_lists *dst, const rc_lists *exact, const rc_node *nodes, int k)
{
    uint32_t n = exact->nodes;
    lists_reset(dst, n);
    knn_item *tmp = xmalloc_array(exact->max_count + 1, sizeof *tmp);
    for (uint32_t i = 0; i < n; i++) {
        uint32_t off = exact->range[2 * i], cnt = exact->range[2 * i + 1];
        for (uint32_t m = 0; m < cnt; m++) {
            uint32_t j = exact->index[off + m];
            double ex = (double)nodes[j].x - nodes[i].x, ey = (double)nodes[j].y - nodes[i].y,
                   ez = (double)nodes[j].z - nodes[i].z;
            tmp[m].d2 = ex * ex + ey * ey + ez * ez;
            tmp[m].j = j;
        }
        qsort(tmp, cnt, sizeof *tmp, knn_cmp);
        uint32_t keep = cnt < (uint32_t)k ? cnt : (uint32_t)k;
        dst->range[2 * i] = (uint32_t)dst->index_count;
        dst->range[2 * i + 1] = keep;
        for (uint32_t m = 0; m < keep; m++)
            lists_push(dst, tmp[m].j);
        dst->max_count = keep > dst->max_count ? keep : dst->max_count;
    }
    free(tmp);
}

uint32_t rc_lists_append_all(rc_lists *l, uint32_t n)
{
    uint32_t off = (uint32_t)l->index_count;
    for (uint32_t i = 0; i < n; i++)
        lists_push(l, i);
    return off;
}

void rc_lists_free(rc_lists *l)
{
    free(l->range);
    free(l->index);
    memset(l, 0, sizeof *l);
}
