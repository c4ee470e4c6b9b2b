/* neighbors_grid.c: neighbour lists from a uniform grid whose cell edge is the query radius.
 *
 * Prepare bins the particles into cells over their bounding box with a stable counting
 * sort (so within a cell particles are in index order); a query scans the 3 x 3 x 3 block
 * of cells around the particle in z, y, x order, keeps |x_i - x_j|^2 < r^2 and sorts the
 * result by index (insertion sort: the runs per cell row are already sorted). Every pair
 * within r lies in that block because the cell edge is >= r. When the box would need more
 * than GRID_MAX_CELLS cells (a few particles flung far apart) the cell edge grows, which
 * stays exact and only costs time. O(n) to build, O(neighbours) per query. */
#include "neighbors.h"

#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define GRID_MAX_CELLS (1u << 24)

typedef struct grid_impl {
    const float *pos;
    uint32_t n;
    float r2;
    float cell, inv_cell;
    float lo[3];
    int dim[3];
    uint32_t *cell_start; /* ncells + 1 */
    size_t cell_cap;
    uint32_t *sorted; /* particle indices by cell */
    uint32_t *cell_of;
    size_t cap;
} grid_impl;

static void *grid_create(void)
{
    return xcalloc(1, sizeof(grid_impl));
}

static void grid_destroy(void *impl)
{
    grid_impl *g = impl;
    if (!g)
        return;
    free(g->cell_start);
    free(g->sorted);
    free(g->cell_of);
    free(g);
}

static inline int grid_coord(const grid_impl *g, float x, int axis)
{
    int c = (int)((x - g->lo[axis]) * g->inv_cell);
    if (c < 0)
        c = 0;
    if (c >= g->dim[axis])
        c = g->dim[axis] - 1;
    return c;
}

static int grid_prepare(void *impl, const float *pos, uint32_t n, float radius, int nthreads)
{
    grid_impl *g = impl;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            float x = pos[3 * (size_t)i + a];
            if (!isfinite(x))
                return -EINVAL;
            lo[a] = fminf(lo[a], x);
            hi[a] = fmaxf(hi[a], x);
        }
    float cell = radius;
    size_t ncells;
    for (;;) {
        ncells = 1;
        for (int a = 0; a < 3; a++) {
            double d = floor((double)(hi[a] - lo[a]) / cell) + 1.0;
            g->dim[a] = (int)d;
            ncells *= (size_t)d;
            if (d > GRID_MAX_CELLS)
                ncells = (size_t)GRID_MAX_CELLS + 1;
        }
        if (ncells <= GRID_MAX_CELLS)
            break;
        cell *= 2.0f;
    }
    g->pos = pos;
    g->n = n;
    g->r2 = radius * radius;
    g->cell = cell;
    g->inv_cell = 1.0f / cell;
    memcpy(g->lo, lo, sizeof lo);
    if (g->cell_cap < ncells + 1) {
        g->cell_cap = ncells + 1;
        g->cell_start = xrealloc_array(g->cell_start, g->cell_cap, sizeof *g->cell_start);
    }
    if (g->cap < n) {
        g->cap = n;
        g->sorted = xrealloc_array(g->sorted, n, sizeof *g->sorted);
        g->cell_of = xrealloc_array(g->cell_of, n, sizeof *g->cell_of);
    }
    memset(g->cell_start, 0, (ncells + 1) * sizeof *g->cell_start);
    for (uint32_t i = 0; i < n; i++) {
        const float *p = pos + 3 * (size_t)i;
        int cx = grid_coord(g, p[0], 0), cy = grid_coord(g, p[1], 1), cz = grid_coord(g, p[2], 2);
        uint32_t c = (uint32_t)(((size_t)cz * (size_t)g->dim[1] + (size_t)cy) * (size_t)g->dim[0] +
                                (size_t)cx);
        g->cell_of[i] = c;
        g->cell_start[c + 1]++;
    }
    for (size_t c = 0; c < ncells; c++)
        g->cell_start[c + 1] += g->cell_start[c];
    /* Stable placement: a running cursor per cell, borrowed from cell_start and restored. */
    for (uint32_t i = 0; i < n; i++)
        g->sorted[g->cell_start[g->cell_of[i]]++] = i;
    for (size_t c = ncells; c > 0; c--)
        g->cell_start[c] = g->cell_start[c - 1];
    g->cell_start[0] = 0;
    return 0;
}

static int grid_query(void *impl, int t, uint32_t i, sph_nb_vec *out)
{
    const grid_impl *g = impl;
    size_t first = out->n;
    const float *p = g->pos + 3 * (size_t)i;
    int c[3] = {grid_coord(g, p[0], 0), grid_coord(g, p[1], 1), grid_coord(g, p[2], 2)};
    int z0 = c[2] > 0 ? c[2] - 1 : 0, z1 = c[2] + 1 < g->dim[2] ? c[2] + 1 : g->dim[2] - 1;
    int y0 = c[1] > 0 ? c[1] - 1 : 0, y1 = c[1] + 1 < g->dim[1] ? c[1] + 1 : g->dim[1] - 1;
    int x0 = c[0] > 0 ? c[0] - 1 : 0, x1 = c[0] + 1 < g->dim[0] ? c[0] + 1 : g->dim[0] - 1;
    for (int z = z0; z <= z1; z++)
        for (int y = y0; y <= y1; y++) {
            size_t row = ((size_t)z * (size_t)g->dim[1] + (size_t)y) * (size_t)g->dim[0];
            /* Cells x0..x1 of one row are contiguous in sorted[]. */
            uint32_t a = g->cell_start[row + (size_t)x0], b = g->cell_start[row + (size_t)x1 + 1];
            for (uint32_t k = a; k < b; k++) {
                uint32_t j = g->sorted[k];
                const float *q = g->pos + 3 * (size_t)j;
                float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
                if (dx * dx + dy * dy + dz * dz < g->r2 && j != i)
                    sph_nb_vec_push(out, j);
            }
        }
    sph_nb_vec_sort_tail(out, first);
    return 0;
}

static void grid_finish(void *impl) {}

static uint64_t grid_regrows(const void *impl)
{
    return 0;
}

const sph_nb_backend sph_nb_grid_backend = {
    .create = grid_create,
    .destroy = grid_destroy,
    .prepare = grid_prepare,
    .query = grid_query,
    .finish = grid_finish,
    .regrows = grid_regrows,
};
