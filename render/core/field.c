/* field.c: double-precision kernel sums and the uniform cell list (field.h).
 *
 * The bounded field's gradient: S^ = A/B, grad S^ = (grad A B - A grad B)/B^2 with
 * grad A = 2 sum K_i grad K_i. Near the edge of the supports B is tiny but the quotient stays
 * bounded (each |2 K_i - S^| <= 2 B), so no special case is needed beyond B = 0.
 *
 * The grid sorts node indices by cell (counting sort) so a query walks 27 contiguous runs.
 * Cell size >= max R guarantees completeness; points outside the grid clamp their cell range
 * and find only the nodes that can reach them.
 */
#include "field.h"

#include "xalloc.h"

#include <math.h>
#include <stdlib.h>

double rc_kernel(double r2, double R, double s)
{
    double q = r2 / (R * R);
    if (!(q < 1.0))
        return 0.0;
    double g = 1.0 - q;
    return s * g * g;
}

double rc_kernel_grad(const rc_node *n, const double x[3], double grad[3])
{
    double dx = x[0] - n->x, dy = x[1] - n->y, dz = x[2] - n->z;
    double R2 = (double)n->r * n->r;
    double q = (dx * dx + dy * dy + dz * dz) / R2;
    if (!(q < 1.0)) {
        grad[0] = grad[1] = grad[2] = 0.0;
        return 0.0;
    }
    double g = 1.0 - q;
    double c = -4.0 * n->s * g / R2;
    grad[0] = c * dx;
    grad[1] = c * dy;
    grad[2] = c * dz;
    return n->s * g * g;
}

void rc_field_acc_init(rc_field_acc *acc)
{
    *acc = (rc_field_acc){0};
}

int rc_field_acc_add(rc_field_acc *acc, const rc_node *n, const double x[3], int with_grad)
{
    double dx = x[0] - n->x, dy = x[1] - n->y, dz = x[2] - n->z;
    double R2 = (double)n->r * n->r;
    double q = (dx * dx + dy * dy + dz * dz) / R2;
    if (!(q < 1.0))
        return 0;
    double g = 1.0 - q;
    double k = n->s * g * g;
    acc->b += k;
    acc->a += k * k;
    if (with_grad) {
        double c = -4.0 * n->s * g / R2;
        double gx = c * dx, gy = c * dy, gz = c * dz;
        acc->gb[0] += gx;
        acc->gb[1] += gy;
        acc->gb[2] += gz;
        acc->ga[0] += k * gx;
        acc->ga[1] += k * gy;
        acc->ga[2] += k * gz;
    }
    return 1;
}

double rc_field_acc_value(const rc_field_acc *acc, rc_field kind)
{
    if (kind == RC_FIELD_CLASSIC)
        return acc->b;
    return acc->b > 0.0 ? acc->a / acc->b : 0.0;
}

void rc_field_acc_gradient(const rc_field_acc *acc, rc_field kind, double grad[3])
{
    if (kind == RC_FIELD_CLASSIC) {
        for (int k = 0; k < 3; k++)
            grad[k] = acc->gb[k];
        return;
    }
    if (!(acc->b > 0.0)) {
        grad[0] = grad[1] = grad[2] = 0.0;
        return;
    }
    double ib = 1.0 / acc->b;
    double shat = acc->a * ib;
    for (int k = 0; k < 3; k++)
        grad[k] = (2.0 * acc->ga[k] - shat * acc->gb[k]) * ib;
}

double rc_field_eval(const rc_node *nodes, uint32_t n, rc_field kind, const double x[3],
                     double grad[3])
{
    rc_field_acc acc;
    rc_field_acc_init(&acc);
    for (uint32_t i = 0; i < n; i++)
        rc_field_acc_add(&acc, &nodes[i], x, grad != NULL);
    if (grad)
        rc_field_acc_gradient(&acc, kind, grad);
    return rc_field_acc_value(&acc, kind);
}

/* ---- the cell list ---- */

#define GRID_MAX_CELLS (8u << 20)

static int grid_coord(const rc_grid *g, double v, int axis)
{
    double c = floor((v - g->lo[axis]) / g->cell);
    if (!(c >= 0.0)) /* also NaN */
        return 0;
    if (c >= g->dim[axis])
        return g->dim[axis] - 1;
    return (int)c;
}

rc_grid *rc_grid_create(const rc_node *nodes, uint32_t n, double cell)
{
    rc_grid *g = xcalloc(1, sizeof *g);
    g->nodes = nodes;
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
        if (nodes[i].r > rmax)
            rmax = nodes[i].r;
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

void rc_grid_destroy(rc_grid *g)
{
    if (!g)
        return;
    free(g->start);
    free(g->index);
    free(g);
}

int rc_grid_visit_box(const rc_grid *g, const double lo[3], const double hi[3],
                      int (*fn)(uint32_t i, void *ctx), void *ctx)
{
    if (g->count == 0)
        return 0;
    int c0[3], c1[3];
    for (int k = 0; k < 3; k++) {
        /* Outside the grid by more than rmax along an axis: nothing can reach the box. */
        double top = g->lo[k] + g->dim[k] * g->cell;
        if (hi[k] + g->rmax < g->lo[k] || lo[k] - g->rmax > top)
            return 0;
        c0[k] = grid_coord(g, lo[k] - g->rmax, k);
        c1[k] = grid_coord(g, hi[k] + g->rmax, k);
    }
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

int rc_grid_accumulate(const rc_grid *g, const double x[3], int with_grad, rc_field_acc *acc)
{
    if (g->count == 0)
        return 0;
    int c0[3], c1[3];
    for (int k = 0; k < 3; k++) {
        double top = g->lo[k] + g->dim[k] * g->cell;
        if (x[k] + g->rmax < g->lo[k] || x[k] - g->rmax > top)
            return 0;
        c0[k] = grid_coord(g, x[k] - g->rmax, k);
        c1[k] = grid_coord(g, x[k] + g->rmax, k);
    }
    int terms = 0;
    for (int z = c0[2]; z <= c1[2]; z++)
        for (int y = c0[1]; y <= c1[1]; y++) {
            size_t row = ((size_t)z * g->dim[1] + y) * g->dim[0];
            uint32_t end = g->start[row + c1[0] + 1];
            for (uint32_t j = g->start[row + c0[0]]; j < end; j++)
                terms += rc_field_acc_add(acc, &g->nodes[g->index[j]], x, with_grad);
        }
    return terms;
}

double rc_grid_eval(const rc_grid *g, rc_field kind, const double x[3], double grad[3])
{
    rc_field_acc acc;
    rc_field_acc_init(&acc);
    rc_grid_accumulate(g, x, grad != NULL, &acc);
    if (grad)
        rc_field_acc_gradient(&acc, kind, grad);
    return rc_field_acc_value(&acc, kind);
}
