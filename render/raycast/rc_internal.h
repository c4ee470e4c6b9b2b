/* rc_internal.h: the CPU-side pieces of the ray caster (raycast.c), one concept per file:
 * neighbour lists (rc_lists.c), interior culling (rc_cull.c), the ambient grid
 * (rc_ambient.c). Not a public API: only render/ and the ray caster's tests include it. */
#ifndef BLOBCAST_RC_INTERNAL_H
#define BLOBCAST_RC_INTERNAL_H

#include "nodeset.h"

#include <stddef.h>
#include <stdint.h>

/* Workspace of one list-building thread, kept between builds (no per-frame allocation). */
typedef struct rc_lists_part {
    uint32_t *index; /* this thread's entries (thread 0 writes rc_lists.index itself) */
    size_t count, cap;
} rc_lists_part;

/* Per-node term lists: node i's terms are index[range[2i] .. range[2i] + range[2i+1]).
 * The other fields are the builder's workspace, reused from build to build. */
typedef struct rc_lists {
    uint32_t *range; /* 2 per node: offset, count */
    uint32_t *index;
    size_t index_count, index_cap;
    uint32_t nodes;
    uint32_t max_count;
    /* workspace (rc_lists.c) */
    size_t range_cap, node_cap, cell_cap;
    uint32_t *cell_start; /* counting sort of the nodes into grid cells */
    uint32_t *sorted;     /* node indices in cell order */
    float *pos;           /* in cell order: node_cap x, then y, z and R */
    uint32_t *cell_of;
    rc_lists_part part; /* the second thread's entries */
} rc_lists;

/* Ball radius of every node for the scene's field (rho_i bounded, R_i classic) into ball. */
void rc_ball_radii(const rc_scene *s, float *ball);
/* Exact lists: every node j whose support reaches ball i, |p_j - p_i| < ball_i + R_j
 * (i itself included; a few j just beyond that reach may be included too, which only adds
 * terms that are 0 on the ball), found with a uniform grid on two threads. Non-finite
 * input never makes it loop or fail, only slow (rc_lists.c). */
void rc_lists_build(rc_lists *l, const rc_node *nodes, const float *ball, uint32_t n);
/* The k nearest (by centre distance) of each exact list, nearest first. */
void rc_lists_knn(rc_lists *dst, const rc_lists *exact, const rc_node *nodes, int k);
/* The identity list 0..n-1 appended as one extra entry (for the brute-force pass); returns
 * its offset in index. */
uint32_t rc_lists_append_all(rc_lists *l, uint32_t n);
void rc_lists_free(rc_lists *l);

/* Marks inside[i] = 1 for every node whose whole ball provably lies strictly inside the
 * surface (field > T everywhere in it), using its exact list. Returns how many. Runs on
 * two threads (pthreads) for large scenes; its cost is bounded (rc_cull.c). */
uint32_t rc_cull_interior(const rc_node *nodes, const float *ball, const rc_lists *exact,
                          float threshold, rc_field field, uint8_t *inside);

/* The ambient grid: res[0..2] voxels over [lo, hi], voxel centres sampled, two floats per
 * voxel (sum K, sum K^2), x fastest. res_max bounds the longest axis. Returns the voxel
 * array (xmalloc'd) and fills res, lo, hi (the grid's box, a little larger than the
 * scene's bounds so that trilinear lookups at the edges see zero). */
float *rc_ambient_build(const rc_node *nodes, uint32_t n, const float bmin[3], const float bmax[3],
                        int res_max, int res[3], float lo[3], float hi[3]);

/* A GL program from the embedded shaders (rc_shader.c): vs + fs, or cs alone (NULL for the
 * stages not used); defines go right after the #version line. Needs a current context.
 * Returns the program, or 0 with "what failed (sources: ...):" and the driver's log in err. */
unsigned rc_shader_program(const char *vs, const char *fs, const char *cs, const char *defines,
                           char *err, size_t errlen);

#endif
