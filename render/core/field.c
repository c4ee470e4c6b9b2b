/* field.c: double-precision kernel sums and the uniform cell list (field.h); the formulas
 * themselves are field_spec.h's.
 *
 * The grid sorts node indices by cell (counting sort) so a query walks 27 contiguous runs.
 * Cell size >= max R guarantees completeness; points outside the grid clamp their cell range
 * and find only the nodes that can reach them.
 */
#include "field.h"

#include "field_spec.h"

#include "xalloc.h"

#include <math.h>
#include <stdlib.h>

double core_kernel(double r2, double R, double s)
{
    return fs_kernel(r2 / (R * R), s);
}

/* Node n's term at x: K, and grad K into grad when grad is not NULL. Returns 0 (grad
 * untouched) outside the support. */
static double node_term(const core_node *n, const double x[3], double grad[3], int *inside)
{
    double dx = x[0] - n->x, dy = x[1] - n->y, dz = x[2] - n->z;
    double ir2 = 1.0 / ((double)n->r * n->r);
    double u = (dx * dx + dy * dy + dz * dz) * ir2;
    *inside = u < 1.0;
    if (!*inside)
        return 0.0;
    if (grad) {
        double c = 2.0 * fs_kernel_slope(u, n->s) * ir2;
        grad[0] = c * dx;
        grad[1] = c * dy;
        grad[2] = c * dz;
    }
    return fs_kernel(u, n->s);
}

/* As node_term, for the kernel matrix g: u = |G (x - p)|^2, grad u = 2 G G (x - p). */
static double node_term_g(const core_node *n, const float *g, const double x[3], double grad[3],
                          int *inside)
{
    const double v[3] = {x[0] - n->x, x[1] - n->y, x[2] - n->z};
    double gv[3];
    double u = fs_aniso_u(g, v, gv);
    *inside = u < 1.0;
    if (!*inside)
        return 0.0;
    if (grad) {
        double ggv[3];
        fs_aniso_apply(g, gv, ggv);
        double c = 2.0 * fs_kernel_slope(u, n->s);
        for (int k = 0; k < 3; k++)
            grad[k] = c * ggv[k];
    }
    return fs_kernel(u, n->s);
}

double core_kernel_grad(const core_node *n, const double x[3], double grad[3])
{
    return core_kernel_grad_g(n, NULL, x, grad);
}

double core_kernel_grad_g(const core_node *n, const float *g, const double x[3], double grad[3])
{
    int inside;
    double k = g ? node_term_g(n, g, x, grad, &inside) : node_term(n, x, grad, &inside);
    if (!inside)
        grad[0] = grad[1] = grad[2] = 0.0;
    return k;
}

const float *core_nodeset_matrix(const core_nodeset *s, uint32_t i)
{
    return s->has_aniso && s->aniso ? s->aniso + 6 * (size_t)i : NULL;
}

double core_node_reach(const core_node *n, const float *g)
{
    return g ? fs_aniso_reach(g) : n->r;
}

void core_field_acc_init(core_field_acc *acc)
{
    *acc = (core_field_acc){0};
}

int core_field_acc_add(core_field_acc *acc, const core_node *n, const double x[3], int with_grad)
{
    return core_field_acc_add_g(acc, n, NULL, x, with_grad);
}

int core_field_acc_add_g(core_field_acc *acc, const core_node *n, const float *gm,
                         const double x[3], int with_grad)
{
    int inside;
    double g[3];
    double k = gm ? node_term_g(n, gm, x, with_grad ? g : NULL, &inside)
                  : node_term(n, x, with_grad ? g : NULL, &inside);
    if (!inside)
        return 0;
    acc->b += k;
    acc->a += k * k;
    if (with_grad)
        for (int i = 0; i < 3; i++) {
            acc->gb[i] += g[i];
            acc->ga[i] += k * g[i];
        }
    return 1;
}

double core_field_acc_value(const core_field_acc *acc, core_field kind)
{
    return fs_value(kind == CORE_FIELD_CLASSIC, acc->a, acc->b);
}

void core_field_acc_gradient(const core_field_acc *acc, core_field kind, double grad[3])
{
    for (int i = 0; i < 3; i++)
        grad[i] =
            fs_slope(kind == CORE_FIELD_CLASSIC, acc->a, acc->b, 2.0 * acc->ga[i], acc->gb[i]);
}

double core_field_eval(const core_node *nodes, uint32_t n, core_field kind, const double x[3],
                       double grad[3])
{
    core_field_acc acc;
    core_field_acc_init(&acc);
    for (uint32_t i = 0; i < n; i++)
        core_field_acc_add(&acc, &nodes[i], x, grad != NULL);
    if (grad)
        core_field_acc_gradient(&acc, kind, grad);
    return core_field_acc_value(&acc, kind);
}

double core_field_eval_scene(const core_nodeset *s, const double x[3], double grad[3])
{
    core_field_acc acc;
    core_field_acc_init(&acc);
    for (uint32_t i = 0; i < s->count; i++)
        core_field_acc_add_g(&acc, &s->nodes[i], core_nodeset_matrix(s, i), x, grad != NULL);
    if (grad)
        core_field_acc_gradient(&acc, s->field, grad);
    return core_field_acc_value(&acc, s->field);
}

/* ---- the cell list ---- */

#define GRID_MAX_CELLS (8u << 20)

static int grid_coord(const core_grid *g, double v, int axis)
{
    double c = floor((v - g->lo[axis]) / g->cell);
    if (!(c >= 0.0)) /* also NaN */
        return 0;
    if (c >= g->dim[axis])
        return g->dim[axis] - 1;
    return (int)c;
}

core_grid *core_grid_create(const core_node *nodes, uint32_t n, double cell)
{
    return core_grid_create_aniso(nodes, NULL, n, cell);
}

core_grid *core_grid_create_scene(const core_nodeset *s, double cell)
{
    return core_grid_create_aniso(s->nodes, core_nodeset_matrix(s, 0), s->count, cell);
}

core_grid *core_grid_create_aniso(const core_node *nodes, const float *aniso, uint32_t n,
                                  double cell)
{
    core_grid *g = xcalloc(1, sizeof *g);
    g->nodes = nodes;
    g->aniso = aniso;
    g->count = n;
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    double rmax = 0.0;
    for (uint32_t i = 0; i < n; i++) {
        const double p[3] = {nodes[i].x, nodes[i].y, nodes[i].z};
        for (int k = 0; k < 3; k++) {
            if (i == 0 || p[k] < lo[k])
                lo[k] = p[k];
            if (i == 0 || p[k] > hi[k])
                hi[k] = p[k];
        }
        double reach = aniso ? fs_aniso_reach(aniso + 6 * (size_t)i) : nodes[i].r;
        if (reach > rmax)
            rmax = reach;
    }
    g->rmax = rmax;
    if (!(cell >= rmax))
        cell = rmax;
    if (!(cell > 0.0))
        cell = 1.0;
    /* Grow the cell until the grid fits. Bounded: 400 steps of 1.25 span 1e38, so only
     * extents that are not finite (inf - inf is NaN, and NaN fits no bound) leave the loop
     * unsatisfied; they get a single cell rather than a loop that never ends. */
    int fits = 0;
    for (int step = 0; step < 400 && !fits; step++) {
        double cells = 1.0;
        for (int k = 0; k < 3; k++)
            cells *= floor((hi[k] - lo[k]) / cell) + 1.0;
        fits = cells <= GRID_MAX_CELLS;
        if (!fits)
            cell *= 1.25;
    }
    g->cell = cell;
    size_t total = 1;
    for (int k = 0; k < 3; k++) {
        g->lo[k] = fits ? lo[k] : 0.0;
        g->dim[k] = fits ? (int)floor((hi[k] - lo[k]) / cell) + 1 : 1;
        total *= (size_t)g->dim[k];
    }
    g->start = xcalloc(total + 1, sizeof *g->start);
    g->index = xmalloc_array(n ? n : 1, sizeof *g->index);
    uint32_t *cellof = xmalloc_array(n ? n : 1, sizeof *cellof);
    for (uint32_t i = 0; i < n; i++) {
        int cx = grid_coord(g, nodes[i].x, 0), cy = grid_coord(g, nodes[i].y, 1),
            cz = grid_coord(g, nodes[i].z, 2);
        cellof[i] = (uint32_t)(((size_t)cz * g->dim[1] + cy) * g->dim[0] + cx);
        g->start[cellof[i] + 1]++;
    }
    for (size_t c = 0; c < total; c++)
        g->start[c + 1] += g->start[c];
    uint32_t *fill = xmalloc_array(total, sizeof *fill);
    for (size_t c = 0; c < total; c++)
        fill[c] = g->start[c];
    for (uint32_t i = 0; i < n; i++)
        g->index[fill[cellof[i]]++] = i;
    free(fill);
    free(cellof);
    return g;
}

void core_grid_destroy(core_grid *g)
{
    if (!g)
        return;
    free(g->start);
    free(g->index);
    free(g);
}

/* The cells [c0, c1] holding every node whose support can reach the box [lo, hi]. Returns 0
 * when none can: an empty grid, or the box outside the grid by more than rmax on an axis. */
static int grid_cells(const core_grid *g, const double lo[3], const double hi[3], int c0[3],
                      int c1[3])
{
    if (g->count == 0)
        return 0;
    for (int k = 0; k < 3; k++) {
        double top = g->lo[k] + g->dim[k] * g->cell;
        if (hi[k] + g->rmax < g->lo[k] || lo[k] - g->rmax > top)
            return 0;
        c0[k] = grid_coord(g, lo[k] - g->rmax, k);
        c1[k] = grid_coord(g, hi[k] + g->rmax, k);
    }
    return 1;
}

int core_grid_visit_box(const core_grid *g, const double lo[3], const double hi[3],
                        int (*fn)(uint32_t i, void *ctx), void *ctx)
{
    int c0[3], c1[3];
    if (!grid_cells(g, lo, hi, c0, c1))
        return 0;
    for (int z = c0[2]; z <= c1[2]; z++)
        for (int y = c0[1]; y <= c1[1]; y++) {
            size_t row = ((size_t)z * g->dim[1] + y) * g->dim[0];
            for (uint32_t j = g->start[row + c0[0]]; j < g->start[row + c1[0] + 1]; j++) {
                int r = fn(g->index[j], ctx);
                if (r)
                    return r;
            }
        }
    return 0;
}

int core_grid_accumulate(const core_grid *g, const double x[3], int with_grad, core_field_acc *acc)
{
    int c0[3], c1[3];
    if (!grid_cells(g, x, x, c0, c1))
        return 0;
    int terms = 0;
    for (int z = c0[2]; z <= c1[2]; z++)
        for (int y = c0[1]; y <= c1[1]; y++) {
            size_t row = ((size_t)z * g->dim[1] + y) * g->dim[0];
            uint32_t end = g->start[row + c1[0] + 1];
            for (uint32_t j = g->start[row + c0[0]]; j < end; j++) {
                uint32_t i = g->index[j];
                const float *gm = g->aniso ? g->aniso + 6 * (size_t)i : NULL;
                terms += core_field_acc_add_g(acc, &g->nodes[i], gm, x, with_grad);
            }
        }
    return terms;
}

double core_grid_eval(const core_grid *g, core_field kind, const double x[3], double grad[3])
{
    core_field_acc acc;
    core_field_acc_init(&acc);
    core_grid_accumulate(g, x, grad != NULL, &acc);
    if (grad)
        core_field_acc_gradient(&acc, kind, grad);
    return core_field_acc_value(&acc, kind);
}
