#!/usr/bin/env python3
"""dualsphysics-like.py IN_%04d.vtk OUT_%04d.vtk: rewrites blobcast-ring export --vtk files
(ASCII) the way DualSPHysics' PartVTK writes its PartFluid_%04d.vtk: a plain title, point
arrays Idp (unsigned_int), Vel (VECTORS), Rhop and Press, no radius. For the gallery's
imported series (docs/make-gallery.sh): blobcast-ring import then has to map the names."""
import sys

src, dst = sys.argv[1], sys.argv[2]
k = 0
while True:
    try:
        lines = open(src % k).read().split("\n")
    except FileNotFoundError:
        break
    out, i = [], 0
    n = 0
    while i < len(lines):
        l = lines[i]
        if i == 1:
            out.append("PartFluid")  # DualSPHysics' title: no blobcast parameters
        elif l.startswith("POINT_DATA"):
            n = int(l.split()[1])
            out.append(l)
            out.append("SCALARS Idp unsigned_int")
            out.append("LOOKUP_TABLE default")
            out.extend(str(j) for j in range(n))
        elif l.startswith("SCALARS radius"):
            i += 2 + n  # the radius is blobcast's, not DualSPHysics'
            continue
        elif l.startswith("VECTORS velocity"):
            out.append("VECTORS Vel float")
        elif l.startswith("SCALARS density"):
            out.append("SCALARS Rhop float")
        elif l.startswith("SCALARS pressure"):
            out.append("SCALARS Press float")
        else:
            out.append(l)
        i += 1
    open(dst % k, "w").write("\n".join(out))
    k += 1
print("%d files" % k)
