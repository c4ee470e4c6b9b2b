/* levelset.c: the narrow-band level set of levelset.h, through the cell list of field.h
 * (core_grid_eval: the exact sum, the same terms the CPU reference and the marching cubes
 * use). One field evaluation per voxel of the box around the support balls. */
#include "levelset.h"

#include "field.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

double core_levelset_default_voxel(const core_nodeset *s, double max_voxels)
{
    if (!s->count)
        return 0.0;
    float *r = xmalloc_array(s->count, sizeof *r);
    for (uint32_t i = 0; i < s->count; i++)
        r[i] = s->nodes[i].r;
    qsort(r, s->count, sizeof *r, cmp_float);
    double v = 0.25 * r[s->count / 2];
    free(r);
    double vol = 1.0;
    for (int k = 0; k < 3; k++)
        vol *= (double)(s->bounds_max[k] - s->bounds_min[k]) + 6.0 * v;
    if (vol / (v * v * v) > max_voxels)
        v = cbrt(vol / max_voxels);
    return v;
}

void core_levelset_free(core_levelset *ls)
{
    free(ls->ijk);
    free(ls->phi);
    memset(ls, 0, sizeof *ls);
}

int core_levelset_sample(const core_nodeset *s, double voxel, double band, core_levelset *ls)
{
    core_levelset_free(ls);
    if (!s->count || !(voxel > 0.0) || !(band > 0.0))
        return -EINVAL;
    int64_t lo[3], hi[3];
    double cells = 1.0;
    for (int k = 0; k < 3; k++) {
        lo[k] = (int64_t)floor(s->bounds_min[k] / voxel) - (int64_t)ceil(band) - 1;
        hi[k] = (int64_t)ceil(s->bounds_max[k] / voxel) + (int64_t)ceil(band) + 1;
        cells *= (double)(hi[k] - lo[k] + 1);
    }
    if (cells > 2147483647.0)
        return -E2BIG;
    /* the kernels the viewer draws: each node's ellipsoid when the scene has them */
    core_grid *g = core_grid_create_scene(s, 0.0);
    size_t cap = 4096;
    ls->ijk = xmalloc_array(cap, 3 * sizeof *ls->ijk);
    ls->phi = xmalloc_array(cap, sizeof *ls->phi);
    ls->voxel = voxel;
    ls->band = band;
    const double T = s->threshold, width = band * voxel;
    for (int64_t k = lo[2]; k <= hi[2]; k++)
        for (int64_t j = lo[1]; j <= hi[1]; j++)
            for (int64_t i = lo[0]; i <= hi[0]; i++) {
                double x[3] = {(double)i * voxel, (double)j * voxel, (double)k * voxel}, gr[3];
                double f = core_grid_eval(g, s->field, x, gr);
                if (f == 0.0)
                    continue; /* outside every support: far outside */
                double gn = sqrt(gr[0] * gr[0] + gr[1] * gr[1] + gr[2] * gr[2]);
                if (!(gn > 0.0))
                    continue;
                double phi = (T - f) / gn;
                if (!(fabs(phi) < width))
                    continue;
                if (ls->count == cap) {
                    cap *= 2;
                    ls->ijk = xrealloc_array(ls->ijk, cap, 3 * sizeof *ls->ijk);
                    ls->phi = xrealloc_array(ls->phi, cap, sizeof *ls->phi);
                }
                int32_t *c = ls->ijk + 3 * ls->count;
                c[0] = (int32_t)i;
                c[1] = (int32_t)j;
                c[2] = (int32_t)k;
                ls->phi[ls->count++] = (float)phi;
            }
    core_grid_destroy(g);
    return 0;
}
