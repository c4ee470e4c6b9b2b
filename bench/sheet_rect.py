#!/usr/bin/env python3
"""sheet_rect.py FRAME.csv EYE AT FOV WxH [XMIN,YMIN]: the pixel rectangle of the dam break's
run-up sheet, chosen from the particle positions (not from any picture), for the thin-sheet
measurement (bench/thin_sheet_scan.sh, docs/raycast-aniso.md "Thin sheets").

FRAME.csv is one frame of `blobcast-ring export DUMP --csv --frame K`. The sheet is every
node with x >= XMIN and y >= YMIN (default 0.9,0.15: within 0.1 m of the dambreak scene's
far wall, x = 1, above the pile at its foot). Each is projected with the renderers' pinhole
camera (render/core/camera.c: up +y, vertical FOV in degrees) and the rectangle is the
bounding box of the projected spheres of a lone node's surface (radius rho = R sqrt(1 -
sqrt(0.4)), the frame's R and T), clipped to the image.

Prints "X0,Y0,X1,Y1 N" (N: the sheet's nodes), or "- 0" when there are fewer than 5 of them
(no sheet yet, or none left). Needs python3 and numpy."""
import sys

import numpy as np


def vec(s):
    v = [float(t) for t in s.split(",")]
    if len(v) != 3:
        sys.exit("sheet_rect.py: want X,Y,Z, not '%s'" % s)
    return np.array(v)


def main():
    if len(sys.argv) < 6 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help") else 2)
    eye, at = vec(sys.argv[2]), vec(sys.argv[3])
    fov = float(sys.argv[4])
    w, h = (int(t) for t in sys.argv[5].split("x"))
    xmin, ymin = (float(t) for t in (sys.argv[6] if len(sys.argv) > 6 else "0.9,0.15").split(","))
    with open(sys.argv[1]) as f:
        head = f.readline().strip().split(",")
    d = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1, ndmin=2)
    if d.shape[0] == 0 or len(np.unique(d[:, head.index("frame")])) != 1:
        sys.exit("sheet_rect.py: %s: want exactly one frame" % sys.argv[1])
    p = d[:, [head.index("x"), head.index("y"), head.index("z")]]
    rho = d[0, head.index("radius")] * np.sqrt(1 - np.sqrt(0.4))
    p = p[(p[:, 0] >= xmin) & (p[:, 1] >= ymin)]
    if len(p) < 5:
        print("- %d" % len(p))
        return
    fw = (at - eye) / np.linalg.norm(at - eye)
    r = np.cross(fw, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, fw)
    v = p - eye
    z = v @ fw
    if np.any(z <= rho):
        sys.exit("sheet_rect.py: a sheet node is behind or at the eye")
    ty = np.tan(np.radians(fov) / 2)
    tx = ty * w / h

    def extent(c, scale):
        # the planes through the eye holding a screen line c = X z touch the sphere of radius
        # rho at X = tan(phi -+ alpha) (phi: the centre's angle, alpha = asin(rho / distance))
        phi = np.arctan2(c, z)
        alpha = np.arcsin(rho / np.hypot(c, z))
        return np.tan(phi - alpha) / scale, np.tan(phi + alpha) / scale

    lo, hi = extent(v @ r, tx)
    x0, x1 = np.floor(np.min((lo + 1) * w / 2)), np.ceil(np.max((hi + 1) * w / 2))
    lo, hi = extent(v @ u, ty)
    y0, y1 = np.floor(np.min((1 - hi) * h / 2)), np.ceil(np.max((1 - lo) * h / 2))
    x0, y0 = max(0, int(x0)), max(0, int(y0))
    x1, y1 = min(w, int(x1)), min(h, int(y1))
    print("%d,%d,%d,%d %d" % (x0, y0, x1, y1, len(p)))


main()
