#!/usr/bin/env python3
"""mesh_volume.py MESH.ply [WATER_M3]: the volume a closed mesh encloses (blobcast-view
--mesh-out, binary PLY), by the divergence theorem: sum over triangles of v0 . (v1 x v2) / 6.
With WATER_M3, also the ratio to it. Standard library only."""
import struct
import sys


def read_ply(path):
    with open(path, "rb") as f:
        nv = nf = 0
        props = []
        while True:
            line = f.readline().decode("ascii").strip()
            if line.startswith("element vertex"):
                nv = int(line.split()[2])
            elif line.startswith("element face"):
                nf = int(line.split()[2])
            elif line.startswith("property") and nf == 0:
                props.append(line.split()[1])
            elif line == "end_header":
                break
        if any(p != "float" for p in props):
            raise SystemExit("mesh_volume: only float vertex properties are read")
        vsize = 4 * len(props)
        vbytes = f.read(nv * vsize)
        verts = [struct.unpack_from("<3f", vbytes, i * vsize) for i in range(nv)]
        faces = []
        for _ in range(nf):
            (k,) = struct.unpack("<B", f.read(1))
            faces.append(struct.unpack("<%dI" % k, f.read(4 * k)))
        return verts, faces


def main():
    verts, faces = read_ply(sys.argv[1])
    vol = 0.0
    for fc in faces:
        a = verts[fc[0]]
        for j in range(1, len(fc) - 1):
            b, c = verts[fc[j]], verts[fc[j + 1]]
            vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                    a[2] * (b[0] * c[1] - b[1] * c[0]))
    vol /= 6.0
    if len(sys.argv) > 2:
        w = float(sys.argv[2])
        print("%s,%.6g,%.6g,%.4f" % (sys.argv[1], vol, w, vol / w))
    else:
        print("%s,%.6g" % (sys.argv[1], vol))


main()
