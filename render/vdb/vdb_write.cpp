// vdb_write.cpp: the only C++ in blobcast: a narrow-band level set into an OpenVDB file
// (Debian's libopenvdb-dev), for Blender's and Houdini's volume importers. Everything about
// the field happens in C (render/core/levelset.c); this file only builds the grid.
#include "vdb_write.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <cerrno>
#include <cstdio>
#include <exception>

extern "C" int bc_vdb_available(void)
{
    return 1;
}

extern "C" int bc_vdb_write_levelset(const char *path, const char *name, double voxel, double band,
                                     size_t count, const int32_t *ijk, const float *phi, char *err,
                                     size_t errlen)
{
    try {
        openvdb::initialize();
        const float bg = (float)(band * voxel);
        openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(bg);
        g->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
        g->setGridClass(openvdb::GRID_LEVEL_SET);
        g->setName(name);
        openvdb::FloatGrid::Accessor a = g->getAccessor();
        for (size_t i = 0; i < count; i++)
            a.setValue(openvdb::Coord(ijk[3 * i], ijk[3 * i + 1], ijk[3 * i + 2]), phi[i]);
        openvdb::tools::signedFloodFill(g->tree());
        openvdb::io::File f(path);
        openvdb::GridPtrVec grids;
        grids.push_back(g);
        f.write(grids);
        f.close();
        return 0;
    } catch (const std::exception &e) {
        std::snprintf(err, errlen, "%s", e.what());
        return -EIO;
    } catch (...) {
        std::snprintf(err, errlen, "OpenVDB failed");
        return -EIO;
    }
}
