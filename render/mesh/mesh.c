/* mesh.c: the triangle mesh container of mcubes.h, its PLY/OBJ writers and a closedness check.
 *
 * PLY is written binary little-endian (compact and exact: floats are not printed); OBJ is
 * text with %.9g so that floats round-trip. open_edges sorts the 3 ntris edge keys
 * (min index << 32 | max index) and counts keys whose run length is not 2.
 */
#include "mcubes.h"

#include "xalloc.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

mesh_tris *mesh_tris_create(void)
{
    return xcalloc(1, sizeof(mesh_tris));
}

void mesh_tris_destroy(mesh_tris *m)
{
    if (!m)
        return;
    free(m->pos);
    free(m->nrm);
    free(m->tri);
    free(m);
}

void mesh_tris_clear(mesh_tris *m)
{
    m->nverts = 0;
    m->ntris = 0;
}

static void le32(uint8_t *p, uint32_t u)
{
    p[0] = (uint8_t)u;
    p[1] = (uint8_t)(u >> 8);
    p[2] = (uint8_t)(u >> 16);
    p[3] = (uint8_t)(u >> 24);
}

static void lef(uint8_t *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    le32(p, u);
}

int mesh_mcubes_write_ply(const mesh_tris *m, const char *path)
{
    FILE *fp = fopen(path, "wb");
    if (!fp)
        return errno ? -errno : -EIO;
    int rc = 0;
    if (fprintf(fp,
                "ply\nformat binary_little_endian 1.0\ncomment blobcast marching cubes\n"
                "element vertex %u\nproperty float x\nproperty float y\nproperty float z\n"
                "property float nx\nproperty float ny\nproperty float nz\n"
                "element face %u\nproperty list uchar uint vertex_indices\nend_header\n",
                m->nverts, m->ntris) < 0)
        rc = -EIO;
    uint8_t buf[24];
    for (uint32_t i = 0; i < m->nverts && !rc; i++) {
        for (int k = 0; k < 3; k++) {
            lef(buf + 4 * k, m->pos[3 * (size_t)i + k]);
            lef(buf + 12 + 4 * k, m->nrm[3 * (size_t)i + k]);
        }
        if (fwrite(buf, 1, 24, fp) != 24)
            rc = -EIO;
    }
    for (uint32_t i = 0; i < m->ntris && !rc; i++) {
        buf[0] = 3;
        for (int k = 0; k < 3; k++)
            le32(buf + 1 + 4 * k, m->tri[3 * (size_t)i + k]);
        if (fwrite(buf, 1, 13, fp) != 13)
            rc = -EIO;
    }
    if (fclose(fp) != 0 && !rc)
        rc = -EIO;
    return rc;
}

int mesh_mcubes_write_obj(const mesh_tris *m, const char *path)
{
    FILE *fp = fopen(path, "w");
    if (!fp)
        return errno ? -errno : -EIO;
    int bad = fprintf(fp, "# blobcast marching cubes: %u vertices, %u triangles\n", m->nverts,
                      m->ntris) < 0;
    for (uint32_t i = 0; i < m->nverts && !bad; i++) {
        const float *p = m->pos + 3 * (size_t)i, *n = m->nrm + 3 * (size_t)i;
        bad |= fprintf(fp, "v %.9g %.9g %.9g\nvn %.9g %.9g %.9g\n", p[0], p[1], p[2], n[0], n[1],
                       n[2]) < 0;
    }
    for (uint32_t i = 0; i < m->ntris && !bad; i++) {
        const uint32_t *t = m->tri + 3 * (size_t)i;
        bad |= fprintf(fp, "f %u//%u %u//%u %u//%u\n", t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1,
                       t[2] + 1, t[2] + 1) < 0;
    }
    if (fclose(fp) != 0)
        bad = 1;
    return bad ? -EIO : 0;
}

uint32_t mesh_tris_clamp_box(mesh_tris *m, const float lo[3], const float hi[3])
{
    uint32_t moved = 0;
    for (uint32_t v = 0; v < m->nverts; v++) {
        float *p = m->pos + 3 * (size_t)v, *n = m->nrm + 3 * (size_t)v;
        int wall = -1;
        for (int k = 0; k < 3; k++) {
            if (p[k] < lo[k]) {
                p[k] = lo[k];
                wall = 2 * k;
            } else if (p[k] > hi[k]) {
                p[k] = hi[k];
                wall = 2 * k + 1;
            }
        }
        if (wall >= 0) {
            /* on the wall: the wall's outward normal (the last one crossed at an edge) */
            n[0] = n[1] = n[2] = 0.0f;
            n[wall / 2] = (wall & 1) ? 1.0f : -1.0f;
            moved++;
        }
    }
    return moved;
}

static int u64_cmp(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

uint64_t mesh_tris_open_edges(const mesh_tris *m)
{
    size_t ne = 3 * (size_t)m->ntris;
    if (ne == 0)
        return 0;
    uint64_t *keys = xmalloc_array(ne, sizeof *keys);
    for (size_t t = 0; t < m->ntris; t++)
        for (int k = 0; k < 3; k++) {
            uint64_t a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            keys[3 * t + k] = a < b ? a << 32 | b : b << 32 | a;
        }
    qsort(keys, ne, sizeof *keys, u64_cmp);
    uint64_t bad = 0;
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        while (j < ne && keys[j] == keys[i])
            j++;
        bad += (j - i) != 2;
        i = j;
    }
    free(keys);
    return bad;
}
