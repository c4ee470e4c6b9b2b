#!/usr/bin/env python3
"""sheet_regions.py MASK.png [X0,Y0,X1,Y1] [MIN_PX] [--colour OUT.png]: the connected regions of a surface mask
(blobcast-bench-aniso-shot's OUT-mask.png: 8-bit grey, non-zero where a ray hit the surface)
inside the pixel rectangle [X0, X1) x [Y0, Y1) (default: the whole image), for the thin-sheet
measurement (docs/gallery.md, "Spheres against anisotropic kernels").

Prints one line: the hit pixels, the 4-connected regions of hit pixels with at least MIN_PX
pixels (default 20), largest first, and the holes: 4-connected regions of missed pixels that
do not touch the rectangle's border (a gap inside the sheet, where beads leave the
background showing through), with at least MIN_PX / 5 pixels. A sheet drawn whole is one
region and no holes; one broken into beads is many regions, or one region full of holes.

--colour OUT.png also writes the regions as a picture (8-bit RGB): inside the rectangle the
largest region pale blue, the other regions of at least MIN_PX pixels each its own vivid
colour, smaller specks grey, the holes dark red; outside it the mask dimmed; the rectangle's
border white.

Needs python3 and numpy only (the PNG is decoded here with zlib)."""
import struct
import sys
import zlib

import numpy as np


def read_gray_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit("sheet_regions.py: %s is not a PNG" % path)
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour != 0 or interlace != 0:
                sys.exit("sheet_regions.py: %s: want 8-bit grey, not interlaced" % path)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    img = np.zeros((h, w), dtype=np.uint8)
    prev = np.zeros(w, dtype=np.int32)
    for y in range(h):
        row = raw[y * (w + 1):(y + 1) * (w + 1)]
        ft, line = row[0], np.frombuffer(row[1:], dtype=np.uint8).astype(np.int32)
        out = np.zeros(w, dtype=np.int32)
        if ft == 0:
            out = line
        elif ft == 2:
            out = (line + prev) & 255
        else:  # 1 (sub), 3 (average), 4 (Paeth) need the pixel to the left
            for x in range(w):
                a = out[x - 1] if x else 0
                b, c = prev[x], prev[x - 1] if x else 0
                if ft == 1:
                    p = a
                elif ft == 3:
                    p = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                out[x] = (line[x] + p) & 255
        img[y] = out
        prev = out
    return img


def regions(m):
    """4-connected components of the boolean image m: (sizes, touches_border, labels), the
    labels 1.. in the order of sizes, 0 outside m."""
    h, w = m.shape
    lab = np.zeros((h, w), dtype=np.int32)
    sizes, border = [], []
    for y0 in range(h):
        for x0 in range(w):
            if not m[y0, x0] or lab[y0, x0]:
                continue
            k = len(sizes) + 1
            lab[y0, x0] = k
            stack, size, edge = [(y0, x0)], 0, False
            while stack:
                y, x = stack.pop()
                size += 1
                edge = edge or y == 0 or x == 0 or y == h - 1 or x == w - 1
                for ny, nx in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
                    if 0 <= ny < h and 0 <= nx < w and m[ny, nx] and not lab[ny, nx]:
                        lab[ny, nx] = k
                        stack.append((ny, nx))
            sizes.append(size)
            border.append(edge)
    return sizes, border, lab


def write_rgb_png(path, rgb):
    h, w, _ = rgb.shape
    raw = b"".join(b"\0" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


PALETTE = [(255, 80, 40), (60, 220, 60), (250, 210, 0), (230, 60, 230), (0, 200, 220),
           (255, 140, 0), (140, 90, 255), (170, 255, 60)]


def colour(img, rect, hs, lab, gs, gb, glab, min_px):
    x0, y0, x1, y1 = rect
    rgb = np.zeros(img.shape + (3,), dtype=np.uint8)
    rgb[img != 0] = (70, 70, 70)
    sub = np.zeros((y1 - y0, x1 - x0, 3), dtype=np.uint8)
    order = sorted(range(len(hs)), key=lambda i: -hs[i])
    for rank, i in enumerate(order):
        c = (170, 200, 255) if rank == 0 else PALETTE[(rank - 1) % len(PALETTE)]
        sub[lab == i + 1] = c if hs[i] >= min_px else (140, 140, 140)
    for i, (s, b) in enumerate(zip(gs, gb)):
        if not b and s >= max(1, min_px // 5):
            sub[glab == i + 1] = (150, 0, 0)
    rgb[y0:y1, x0:x1] = sub
    rgb[y0, x0:x1] = rgb[y1 - 1, x0:x1] = 255
    rgb[y0:y1, x0] = rgb[y0:y1, x1 - 1] = 255
    return rgb


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) > 1 else 2)
    args, out = list(sys.argv), None
    if "--colour" in args:
        i = args.index("--colour")
        if i + 1 >= len(args):
            sys.exit("sheet_regions.py: --colour needs a file name")
        out = args[i + 1]
        del args[i:i + 2]
    sys.argv = args
    img = read_gray_png(sys.argv[1])
    h, w = img.shape
    x0, y0, x1, y1 = 0, 0, w, h
    if len(sys.argv) > 2:
        try:
            x0, y0, x1, y1 = (int(v) for v in sys.argv[2].split(","))
        except ValueError:
            sys.exit("sheet_regions.py: want the rectangle as X0,Y0,X1,Y1, not '%s'" % sys.argv[2])
    min_px = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    m = img[y0:y1, x0:x1] != 0
    if not (0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h):
        sys.exit("sheet_regions.py: rectangle %d,%d,%d,%d not inside the %dx%d image" %
                 (x0, y0, x1, y1, w, h))
    hs, _, lab = regions(m)
    big = sorted((s for s in hs if s >= min_px), reverse=True)
    gs, gb, glab = regions(~m)
    holes = sorted((s for s, b in zip(gs, gb) if not b and s >= max(1, min_px // 5)), reverse=True)
    print("rect %d,%d,%d,%d hits %d regions>=%dpx %d (all %d) largest %s holes>=%dpx %d %s" %
          (x0, y0, x1, y1, int(m.sum()), min_px, len(big), len(hs),
           " ".join(str(s) for s in big[:6]) or "-", max(1, min_px // 5), len(holes),
           " ".join(str(s) for s in holes[:6]) or "-"))
    if out:
        write_rgb_png(out, colour(img, (x0, y0, x1, y1), hs, lab, gs, gb, glab, min_px))


main()
