#!/usr/bin/env python3
"""normal_stats.py NORMAL.pfm X0,Y0,X1,Y1 [AXIS]: the angle of a viewer's normal buffer
(blobcast-view --write normal: 3 floats per pixel, zero where the ray missed) off the axis
(default y: still water seen from above) over the pixel rectangle [X0, X1) x [Y0, Y1), rows
counted from the top; prints the hit pixels, RMS, p95 and max in degrees. Standard library
only."""
import math
import struct
import sys


def read_pfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        ch = 3 if kind == b"PF" else 1
        fmt = ("<" if scale < 0 else ">") + "%df" % (w * h * ch)
        data = struct.unpack(fmt, f.read(4 * w * h * ch))
    return w, h, ch, data


def main():
    w, h, ch, d = read_pfm(sys.argv[1])
    x0, y0, x1, y1 = map(int, sys.argv[2].split(","))
    axis = "xyz".index(sys.argv[3]) if len(sys.argv) > 3 else 1
    ang = []
    for y in range(y0, y1):
        row = h - 1 - y  # PFM rows run bottom to top
        for x in range(x0, x1):
            n = d[3 * (row * w + x):3 * (row * w + x) + 3]
            norm = math.sqrt(n[0] ** 2 + n[1] ** 2 + n[2] ** 2)
            if norm < 0.5:
                continue
            c = max(-1.0, min(1.0, n[axis] / norm))
            ang.append(math.degrees(math.acos(c)))
    ang.sort()
    if not ang:
        print("no hit pixels")
        return 1
    rms = math.sqrt(sum(a * a for a in ang) / len(ang))
    print("%s: %d pixels, normal off %s: RMS %.2f deg, p95 %.2f deg, max %.2f deg" %
          (sys.argv[1], len(ang), "xyz"[axis], rms, ang[int(0.95 * (len(ang) - 1))], ang[-1]))
    return 0


sys.exit(main())
