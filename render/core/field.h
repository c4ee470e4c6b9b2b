/* field.h: the node field in double precision, for every C consumer (CPU reference, marching
 * cubes, tests, the GL side's CPU checks).
 *
 * The kernel K_i, the classic field S = B = sum K_i, the bounded field S^ = A / B with
 * A = sum K_i^2, and their gradients are defined once, in field_spec.h.
 * An core_field_acc accumulates (B, A, grad B, grad A) term by term, so a neighbour-limited
 * sum (or an ambient-grid one) can add its own terms and share the final formulas.
 *
 * core_grid is a uniform cell list over the node centres with cell size >= the largest R, so
 * the nodes whose support reaches a point lie in the 27 cells around it: its sums hold
 * exactly the nonzero terms of the full sum (the same terms, in another order).
 * Thread safety: a built grid is read-only; any number of threads may query it.
 */
#ifndef BLOBCAST_FIELD_H
#define BLOBCAST_FIELD_H

#include "nodeset.h"

#include <stdint.h>

typedef struct core_field_acc {
    double b, a;  /* sum K, sum K^2 */
    double gb[3]; /* sum grad K */
    double ga[3]; /* sum K grad K (grad A = 2 ga) */
} core_field_acc;

/* K of one node at squared distance r2 (0 outside the support). */
double core_kernel(double r2, double R, double s);
/* K and grad K of node n at x; returns K (grad zero outside the support). */
double core_kernel_grad(const core_node *n, const double x[3], double grad[3]);

/* The kernel matrix of node i of s (6 floats, field_spec.h's layout), or NULL when the
 * scene's kernels are spheres (has_aniso 0). Valid while s's nodes are unchanged. */
const float *core_nodeset_matrix(const core_nodeset *s, uint32_t i);
/* Radius of the centred sphere that holds node n's support: R for a sphere (g NULL), else
 * 1/sigma_min(G) (fs_aniso_reach, never too small). */
double core_node_reach(const core_node *n, const float *g);
/* K and grad K of node n with matrix g (NULL: its sphere) at x; as core_kernel_grad. */
double core_kernel_grad_g(const core_node *n, const float *g, const double x[3], double grad[3]);

void core_field_acc_init(core_field_acc *acc);
/* Adds node n's term at x (nothing when x lies outside n's support). With_grad 0 skips the
 * gradient sums. Returns 1 when the term was nonzero. */
int core_field_acc_add(core_field_acc *acc, const core_node *n, const double x[3], int with_grad);
/* As core_field_acc_add, for node n with kernel matrix g (NULL: its sphere, bit for bit
 * core_field_acc_add). */
int core_field_acc_add_g(core_field_acc *acc, const core_node *n, const float *g, const double x[3],
                         int with_grad);
/* The field value from the sums (classic B, bounded A/B or 0). */
double core_field_acc_value(const core_field_acc *acc, core_field kind);
/* The field gradient from the sums (zero where B = 0). */
void core_field_acc_gradient(const core_field_acc *acc, core_field kind, double grad[3]);

/* Full sum over n nodes: value at x, and its gradient when grad is not NULL. */
double core_field_eval(const core_node *nodes, uint32_t n, core_field kind, const double x[3],
                       double grad[3]);
/* Full sum over a scene's nodes with its kernels (anisotropic when has_aniso) and field. */
double core_field_eval_scene(const core_nodeset *s, const double x[3], double grad[3]);

/* ---- the cell list ---- */
typedef struct core_grid {
    const core_node *nodes; /* borrowed: must outlive the grid and not change */
    const float *aniso;   /* borrowed likewise: 6 per node, or NULL (spheres) */
    uint32_t count;
    double lo[3]; /* corner of cell (0,0,0) */
    double cell;  /* cell edge, >= max R (max reach with aniso) */
    int dim[3];
    uint32_t *start; /* dim product + 1 offsets into index */
    uint32_t *index; /* node indices grouped by cell */
    double rmax;     /* largest R (largest core_node_reach with aniso) */
} core_grid;

/* Builds a grid over nodes (borrowed). cell <= 0 picks max R; a cell smaller than max R is
 * raised to max R; the cell grows further if the grid would exceed ~8M cells. */
core_grid *core_grid_create(const core_node *nodes, uint32_t n, double cell);
/* As core_grid_create, for nodes with kernel matrices aniso (6 per node, borrowed; NULL:
 * spheres, the same grid as core_grid_create): R becomes each node's core_node_reach. */
core_grid *core_grid_create_aniso(const core_node *nodes, const float *aniso, uint32_t n,
                                  double cell);
/* The grid of a scene's nodes and kernels (borrowed). */
core_grid *core_grid_create_scene(const core_nodeset *s, double cell);
void core_grid_destroy(core_grid *g); /* NULL is a no-op */
/* Accumulates every node whose support contains x (the exact nonzero terms). Returns the
 * number of nonzero terms. */
int core_grid_accumulate(const core_grid *g, const double x[3], int with_grad, core_field_acc *acc);
/* Value (and gradient when grad is not NULL) at x: equals core_field_eval over all nodes. */
double core_grid_eval(const core_grid *g, core_field kind, const double x[3], double grad[3]);
/* Calls fn(i, ctx) for every node whose centre lies in a cell overlapping the box [lo, hi]
 * grown by max R, i.e. a superset of the nodes whose support meets the box; stops early and
 * returns fn's value when fn returns nonzero. */
int core_grid_visit_box(const core_grid *g, const double lo[3], const double hi[3],
                        int (*fn)(uint32_t i, void *ctx), void *ctx);

#endif
