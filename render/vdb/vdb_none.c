/* vdb_none.c: vdb_write.h in a build without OpenVDB (-DBLOBCAST_OPENVDB=OFF, or no
 * libopenvdb-dev): every write is refused with one line saying so. */
#include "vdb_write.h"

#include <errno.h>
#include <stdio.h>

int bc_vdb_available(void)
{
    return 0;
}

int bc_vdb_write_levelset(const char *path, const char *name, double voxel, double band,
                          size_t count, const int32_t *ijk, const float *phi, char *err,
                          size_t errlen)
{
    (void)path, (void)name, (void)voxel, (void)band, (void)count, (void)ijk, (void)phi;
    snprintf(err, errlen,
             "this build has no OpenVDB (install libopenvdb-dev and configure "
             "again)");
    return -ENOSYS;
}
