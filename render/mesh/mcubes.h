/* mcubes.h: the marching-cubes baseline: an indexed triangle mesh of the same field
 * (bounded or classic, the scene's threshold) on a grid over the scene's bounds, its PLY and
 * OBJ writers, and a CPU rasteriser that renders a mesh with the shared camera into the
 * mask/depth/normal buffers the metrics compare (so MC error is measurable without GL).
 *
 * Grid: cubic cells of edge h = (longest extent of the scene bounds) / n, one padding cell
 * on every side (so the surface never touches the grid's boundary and a mesh of a bounded
 * scene is closed). Inside is field >= T, as in cpuref.h. Memory stays O(n^2): the field
 * is evaluated one z-layer at a time by splatting every node's kernel into the layer, which
 * sums exactly the nonzero terms (the full sum).
 *
 * Vertices: one per grid edge with a sign change, at the root of the linear interpolant,
 * optionally refined by refine_steps bisection steps on the true field along the edge (then
 * interpolated in the final bracket). Normals: -grad/|grad| of the true field at the vertex.
 * Triangles: per cube, the sign-change edges are joined into closed loops face by face (a face
 * with four crossings separates its two inside corners, a rule both cubes sharing the face
 * agree on, so the mesh is watertight), then fan-triangulated and oriented so that the
 * geometric normal agrees with the vertex normals (outwards).
 */
#ifndef BLOBCAST_MCUBES_H
#define BLOBCAST_MCUBES_H

#include "camera.h"
#include "nodeset.h"

#include <stdint.h>

typedef struct mesh_tris {
    float *pos;    /* 3 per vertex */
    float *nrm;    /* 3 per vertex, unit, outwards */
    uint32_t *tri; /* 3 vertex indices per triangle, counter-clockwise seen from outside */
    uint32_t nverts, ntris;
    uint32_t vcap, tcap;
} mesh_tris;

mesh_tris *mesh_tris_create(void);
void mesh_tris_destroy(mesh_tris *m); /* NULL is a no-op */
void mesh_tris_clear(mesh_tris *m);

typedef struct mesh_mcubes_opts {
    int n;            /* cells along the longest axis of the bounds: 4..1024 (32..512 typical) */
    int refine_steps; /* bisection steps on the true field per vertex: 0..40 (0 = linear) */
} mesh_mcubes_opts;

mesh_mcubes_opts mesh_mcubes_opts_default(void); /* n 64, refine_steps 0 */

typedef struct mesh_mcubes_stats {
    int dims[3];           /* grid cells per axis (padding included) */
    double h;              /* cell edge */
    uint64_t kernel_evals; /* kernel terms splatted into the layers */
} mesh_mcubes_stats;

/* Extracts the mesh of scene s into out (cleared first). stats may be NULL. Returns 0, or
 * -EINVAL for bad options, -E2BIG when the mesh would exceed 2^32 - 1 vertices. */
int mesh_mcubes_extract(const core_nodeset *s, const mesh_mcubes_opts *opts, mesh_tris *out,
                        mesh_mcubes_stats *stats);

/* Binary little-endian PLY (vertex x y z nx ny nz float, face list uchar/uint) and Wavefront
 * OBJ (v, vn, f i//i). Return 0 or a negative errno. */
int mesh_mcubes_write_ply(const mesh_tris *m, const char *path);
int mesh_mcubes_write_obj(const mesh_tris *m, const char *path);

/* Ray casts the mesh through every pixel centre of camera c (camera.h) with a z-buffer:
 * mask 255/0, depth t along the unit view ray (0 = no hit), normal interpolated from the
 * vertex normals and normalised (0 where no hit), each of c's size, top row first; any of
 * mask/normal may be NULL. Triangles are binned by their screen-space bounds; a triangle
 * reaching behind the eye plane is tested against every pixel. Returns 0 or -EINVAL. */
int mesh_raster(const mesh_tris *m, const core_camera *c, uint8_t *mask, float *depth,
                float *normal);

/* Clips the mesh to the box [lo, hi] (a simulator's tank) by moving every vertex outside it
 * onto the box, its normal then the wall's outward normal. The surface's part beyond a wall
 * (a fluid's support balls reach past the floor) becomes a flat cap on the wall: the
 * topology is unchanged, so a closed mesh stays closed. Returns the vertices moved. */
uint32_t mesh_tris_clamp_box(mesh_tris *m, const float lo[3], const float hi[3]);

/* Counts edges used by other than exactly two triangles (0 for a closed manifold mesh). */
uint64_t mesh_tris_open_edges(const mesh_tris *m);

#endif
