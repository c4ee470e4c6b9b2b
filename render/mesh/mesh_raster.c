/* mesh_raster.c: CPU ray casting of a triangle mesh with the shared camera (mcubes.h), so
 * marching cubes is measured against the CPU reference with the same metrics as GL.
 *
 * Each triangle is projected to a conservative pixel rectangle (its vertices' projections,
 * one pixel of margin; every pixel when a vertex lies at or behind the eye plane), and every
 * pixel centre's ray in that rectangle is intersected with the triangle exactly
 * (Moller-Trumbore in double precision), so depth is t along the unit view ray as in cpuref.h
 * and a z-buffer keeps the nearest. Normals interpolate the vertex normals barycentrically.
 * Reference: T. Moller, B. Trumbore, "Fast, minimum storage ray-triangle intersection", 1997.
 */
#include "mcubes.h"

#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

int mesh_raster(const mesh_tris *m, const core_camera *c, uint8_t *mask, float *depth,
                float *normal)
{
    if (!depth || c->width <= 0 || c->height <= 0 || c->width > 16384 || c->height > 16384)
        return -EINVAL;
    const int w = c->width, h = c->height;
    const size_t n = (size_t)w * h;
    double *dirs = xmalloc_array(n, 3 * sizeof *dirs);
    double *zb = xmalloc_array(n, sizeof *zb);
    double *bary = xmalloc_array(n, 2 * sizeof *bary);
    uint32_t *tri_of = xmalloc_array(n, sizeof *tri_of);
    double o[3];
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            size_t p = (size_t)j * w + i;
            core_camera_ray(c, i + 0.5, j + 0.5, o, dirs + 3 * p);
            zb[p] = INFINITY;
            tri_of[p] = UINT32_MAX;
        }
    double f[3], r[3], u[3];
    core_camera_basis(c, f, r, u);
    const double ty = tan(c->fov_deg * M_PI / 360.0), tx = ty * w / h;
    for (uint32_t t = 0; t < m->ntris; t++) {
        const uint32_t *tv = m->tri + 3 * (size_t)t;
        double v[3][3];
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        int behind = 0;
        for (int k = 0; k < 3; k++) {
            for (int q = 0; q < 3; q++)
                v[k][q] = m->pos[3 * (size_t)tv[k] + q];
            double d[3] = {v[k][0] - o[0], v[k][1] - o[1], v[k][2] - o[2]};
            double z = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
            if (!(z > 1e-12)) {
                behind = 1;
                continue;
            }
            double X = (d[0] * r[0] + d[1] * r[1] + d[2] * r[2]) / z;
            double Y = (d[0] * u[0] + d[1] * u[1] + d[2] * u[2]) / z;
            double px = (X / tx + 1.0) * 0.5 * w, py = (1.0 - Y / ty) * 0.5 * h;
            x0 = px < x0 ? px : x0;
            x1 = px > x1 ? px : x1;
            y0 = py < y0 ? py : y0;
            y1 = py > y1 ? py : y1;
        }
        int i0, i1, j0, j1;
        if (behind) {
            i0 = 0, i1 = w - 1, j0 = 0, j1 = h - 1;
        } else {
            if (x1 < -1.0 || y1 < -1.0 || x0 > w + 1.0 || y0 > h + 1.0)
                continue;
            i0 = x0 - 1.0 < 0.0 ? 0 : (int)(x0 - 1.0);
            j0 = y0 - 1.0 < 0.0 ? 0 : (int)(y0 - 1.0);
            i1 = x1 + 1.0 >= w ? w - 1 : (int)(x1 + 1.0);
            j1 = y1 + 1.0 >= h ? h - 1 : (int)(y1 + 1.0);
        }
        double e1[3], e2[3], s[3];
        for (int q = 0; q < 3; q++) {
            e1[q] = v[1][q] - v[0][q];
            e2[q] = v[2][q] - v[0][q];
            s[q] = o[q] - v[0][q];
        }
        double sxe1[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2],
                          s[0] * e1[1] - s[1] * e1[0]};
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                size_t p = (size_t)j * w + i;
                const double *d = dirs + 3 * p;
                double pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2],
                                d[0] * e2[1] - d[1] * e2[0]};
                double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
                if (det == 0.0)
                    continue;
                double id = 1.0 / det;
                double bu = (s[0] * pv[0] + s[1] * pv[1] + s[2] * pv[2]) * id;
                if (bu < 0.0 || bu > 1.0)
                    continue;
                double bv = (d[0] * sxe1[0] + d[1] * sxe1[1] + d[2] * sxe1[2]) * id;
                if (bv < 0.0 || bu + bv > 1.0)
                    continue;
                double tt = (e2[0] * sxe1[0] + e2[1] * sxe1[1] + e2[2] * sxe1[2]) * id;
                if (tt > 0.0 && tt < zb[p]) {
                    zb[p] = tt;
                    tri_of[p] = t;
                    bary[2 * p] = bu;
                    bary[2 * p + 1] = bv;
                }
            }
    }
    for (size_t p = 0; p < n; p++) {
        int hit = tri_of[p] != UINT32_MAX;
        if (mask)
            mask[p] = hit ? 255 : 0;
        depth[p] = hit ? (float)zb[p] : 0.0f;
        if (!normal)
            continue;
        float *np = normal + 3 * p;
        if (!hit) {
            np[0] = np[1] = np[2] = 0.0f;
            continue;
        }
        const uint32_t *tv = m->tri + 3 * (size_t)tri_of[p];
        double bu = bary[2 * p], bv = bary[2 * p + 1], b0 = 1.0 - bu - bv, nn[3], l = 0.0;
        for (int q = 0; q < 3; q++) {
            nn[q] = b0 * m->nrm[3 * (size_t)tv[0] + q] + bu * m->nrm[3 * (size_t)tv[1] + q] +
                    bv * m->nrm[3 * (size_t)tv[2] + q];
            l += nn[q] * nn[q];
        }
        l = sqrt(l);
        for (int q = 0; q < 3; q++)
            np[q] = l > 0.0 ? (float)(nn[q] / l) : 0.0f;
    }
    free(dirs);
    free(zb);
    free(bary);
    free(tri_of);
    return 0;
}
