/* levelset.h: a frame's field as a narrow-band level set on a voxel grid, for volume files
 * (OpenVDB, render/vdb/). Sampled from the exact field (field.h), not from a mesh.
 *
 * The value at a voxel centre x = (i, j, k) * voxel is the signed distance to the surface
 * {field = T}, to first order: phi = (T - f(x)) / |grad f(x)|, negative inside (OpenVDB's
 * level-set convention). It is exact where the surface is (phi = 0 there), so the zero
 * crossing between two voxels is the field's own surface to within the interpolation's
 * second-order error. Only voxels with |phi| < band * voxel are kept: the narrow band.
 * The kernels are the scene's (each node's ellipsoid when it has_aniso), as drawn.
 */
#ifndef BLOBCAST_LEVELSET_H
#define BLOBCAST_LEVELSET_H

#include "nodeset.h"

#include <stddef.h>
#include <stdint.h>

typedef struct core_levelset {
    double voxel; /* edge length in scene units */
    double band;  /* half-width of the band, in voxels */
    size_t count;
    int32_t *ijk; /* 3 per voxel, owned */
    float *phi;   /* one per voxel, owned, in scene units */
} core_levelset;

/* The voxel edge a scene gets by default: a quarter of the median support radius, grown
 * so that the box around the nodes holds at most max_voxels voxels. */
double core_levelset_default_voxel(const core_nodeset *s, double max_voxels);
/* Samples s into ls (replacing its contents). Returns 0, or -EINVAL for an empty scene or a
 * voxel <= 0, -E2BIG when the box would hold more than 2^31 voxels. */
int core_levelset_sample(const core_nodeset *s, double voxel, double band, core_levelset *ls);
void core_levelset_free(core_levelset *ls); /* leaves ls empty; a zeroed ls is empty */

#endif
