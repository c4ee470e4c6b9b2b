/* nodefile_spacing.c: the median nearest-neighbour spacing of a node table (nodefile.h),
 * which sizes the default radius of a file that has none and judges a given one. */
#include "nodefile.h"

#include "xalloc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- spacing ---- */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Nearest-neighbour distances through a uniform grid whose cell holds ~2 nodes on average
 * over the bounding box; each query searches shells of cells outwards until the shell's
 * nearest face is farther than the best distance found. */
double nf_median_spacing(const float *p, uint32_t n)
{
    return nf_median_spacing_stop(p, n, NULL);
}

double nf_median_spacing_stop(const float *p, uint32_t n, const volatile sig_atomic_t *stop)
{
    if (n < 2)
        return 0.0;
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = p[k];
    for (uint32_t i = 1; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double v = p[3 * (size_t)i + k];
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
    double ext = 0.0;
    for (int k = 0; k < 3; k++)
        ext = hi[k] - lo[k] > ext ? hi[k] - lo[k] : ext;
    if (!(ext > 0.0))
        return 0.0;
    /* cell from the box volume (flat boxes: treat missing extents as one cell) */
    int dims = 0;
    double vol = 1.0;
    for (int k = 0; k < 3; k++)
        if (hi[k] - lo[k] > ext * 1e-6) {
            vol *= hi[k] - lo[k];
            dims++;
        }
    double cell = pow(vol * 2.0 / n, 1.0 / dims);
    if (!(cell > ext / 256.0))
        cell = ext / 256.0; /* at most 256 cells per axis: 16 M cells, bounded memory */
    int dim[3];
    size_t total = 1;
    for (int k = 0; k < 3; k++) {
        dim[k] = (int)((hi[k] - lo[k]) / cell) + 1;
        total *= (size_t)dim[k];
    }
    uint32_t *start = xcalloc(total + 1, sizeof *start), *idx = xmalloc_array(n, sizeof *idx);
    uint32_t *cellof = xmalloc_array(n, sizeof *cellof);
    for (uint32_t i = 0; i < n; i++) {
        size_t ci = 0;
        for (int k = 2; k >= 0; k--) {
            int c = (int)((p[3 * (size_t)i + k] - lo[k]) / cell);
            c = c < 0 ? 0 : c >= dim[k] ? dim[k] - 1 : c;
            ci = ci * (size_t)dim[k] + (size_t)c;
        }
        cellof[i] = (uint32_t)ci;
        start[ci + 1]++;
    }
    for (size_t c = 0; c < total; c++)
        start[c + 1] += start[c];
    uint32_t *fill = xmalloc_array(total, sizeof *fill);
    memcpy(fill, start, total * sizeof *fill);
    for (uint32_t i = 0; i < n; i++)
        idx[fill[cellof[i]]++] = i;
    free(fill);
    double *nn = xmalloc_array(n, sizeof *nn);
    int maxdim = dim[0] > dim[1] ? dim[0] : dim[1];
    maxdim = dim[2] > maxdim ? dim[2] : maxdim;
    int stopped = 0;
    for (uint32_t i = 0; i < n && !stopped; i++) {
        if ((i & 4095) == 0 && stop && *stop) {
            stopped = 1;
            break;
        }
        const float *q = p + 3 * (size_t)i;
        int c0[3];
        for (int k = 0; k < 3; k++) {
            int c = (int)((q[k] - lo[k]) / cell);
            c0[k] = c < 0 ? 0 : c >= dim[k] ? dim[k] - 1 : c;
        }
        double best = INFINITY;
        for (int s = 0; s <= maxdim; s++) {
            /* every cell of shell s is at least (s - 1) cells away; a coincident node
             * ends the search (a pile of them would otherwise scan each other: n^2) */
            if (best == 0.0 || (s > 0 && (double)(s - 1) * cell > sqrt(best)))
                break;
            for (int dz = -s; dz <= s; dz++)
                for (int dy = -s; dy <= s; dy++)
                    for (int dx = -s; dx <= s; dx++) {
                        if (abs(dx) != s && abs(dy) != s && abs(dz) != s)
                            continue;
                        int cx = c0[0] + dx, cy = c0[1] + dy, cz = c0[2] + dz;
                        if (cx < 0 || cy < 0 || cz < 0 || cx >= dim[0] || cy >= dim[1] ||
                            cz >= dim[2])
                            continue;
                        size_t ci = ((size_t)cz * dim[1] + cy) * dim[0] + cx;
                        for (uint32_t t = start[ci]; t < start[ci + 1]; t++) {
                            uint32_t j = idx[t];
                            if (j == i)
                                continue;
                            const float *o = p + 3 * (size_t)j;
                            double ddx = (double)o[0] - q[0], ddy = (double)o[1] - q[1],
                                   ddz = (double)o[2] - q[2];
                            double d2 = ddx * ddx + ddy * ddy + ddz * ddz;
                            if (d2 < best)
                                best = d2;
                            if (best == 0.0)
                                break;
                        }
                    }
        }
        nn[i] = sqrt(best);
    }
    if (stopped) {
        free(nn);
        free(start);
        free(idx);
        free(cellof);
        return -1.0;
    }
    qsort(nn, n, sizeof *nn, cmp_double);
    double med = nn[n / 2];
    free(nn);
    free(start);
    free(idx);
    free(cellof);
    return isfinite(med) ? med : 0.0;
}
