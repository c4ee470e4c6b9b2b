/* vdb_write.h: OpenVDB files from C. The one C++ file (vdb_write.cpp, libopenvdb) stays
 * behind this interface; a build without OpenVDB links vdb_none.c, whose functions refuse. */
#ifndef BLOBCAST_VDB_WRITE_H
#define BLOBCAST_VDB_WRITE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* 1 when this build writes OpenVDB files. */
int bc_vdb_available(void);
/* Writes one float level-set grid named name to path: count voxels at ijk (3 each) with
 * values phi (scene units, negative inside), voxel edge voxel, background band * voxel;
 * the inside is flood-filled negative. Returns 0, or a negative errno-style code with a
 * message in err. Thread safety: one call at a time. */
int bc_vdb_write_levelset(const char *path, const char *name, double voxel, double band,
                          size_t count, const int32_t *ijk, const float *phi, char *err,
                          size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
