#!/usr/bin/env python3
"""vdb_check.py FILE.vdb DEPTH.pfm EYE_Z: opens the level set with OpenVDB's own reader
(Debian's python3-openvdb) and compares its zero crossing with the ray caster's surface,
for test_view_cli. The camera looks down -z from (0, 0, EYE_Z) at the origin; the centre
pixel of DEPTH.pfm (an odd size: its ray is the axis; blobcast-view --write depth: t along
the ray, 0 = no hit) gives the
surface at z = EYE_Z - t. Along x = y = 0 the grid's values, linearly interpolated, cross
zero at z0. Prints "voxel z_raycast z_vdb class"; exits 1 when the file does not read as a
level set or no crossing is found."""
import struct
import sys

import pyopenvdb as vdb

path, pfm, eye_z = sys.argv[1], sys.argv[2], float(sys.argv[3])
grids = vdb.readAllGridMetadata(path)
g = vdb.read(path, grids[0].name)
if g.gridClass != vdb.GridClass.LEVEL_SET:
    print("not a level set:", g.gridClass)
    sys.exit(1)
dx = g.transform.voxelSize()[0]
with open(pfm, "rb") as f:
    assert f.readline().strip() == b"Pf"
    w, h = map(int, f.readline().split())
    scale = float(f.readline())
    data = f.read()
fmt = "<" if scale < 0 else ">"
t = struct.unpack_from(fmt + "f", data, 4 * ((h // 2) * w + w // 2))[0]
if t <= 0:
    print("the centre ray hit nothing")
    sys.exit(1)
z_rc = eye_z - t
acc = g.getConstAccessor()
# from the top of the band downwards: the first sign change is the top surface
k = int(round(z_rc / dx)) + 6
prev = acc.getValue((0, 0, k))
z0 = None
for kk in range(k - 1, k - 40, -1):
    v = acc.getValue((0, 0, kk))
    if prev > 0 >= v:
        z0 = (kk + 1 - prev / (prev - v)) * dx
        break
    prev = v
if z0 is None:
    print("no zero crossing along x = y = 0 near z =", z_rc)
    sys.exit(1)
print("%.9g %.9g %.9g %s" % (dx, z_rc, z0, g.gridClass))
