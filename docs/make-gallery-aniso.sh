#!/bin/sh
# make-gallery-aniso.sh: re-creates the gallery's "Spheres against anisotropic kernels" pairs
# (docs/gallery.md): the same frames drawn by the GL ray caster with every node a sphere
# (--surface iso) and with the kernels the simulator published (--surface aniso, the
# default), normal shading, 480x360, and the masks of the dam-break sheet counted into
# connected regions and holes (bench/sheet_regions.py). make-gallery.sh runs it; alone:
#   sh docs/make-gallery-aniso.sh            # from the repository root, after building
# GALLERY_WORK=DIR keeps the dumps (and reuses those already there), as make-gallery.sh does.
set -eu
BIN=${BIN:-build/bin}
D=${GALLERY_WORK:-${TMPDIR:-/tmp}/blobcast-gallery-aniso.$$}
IMG=docs/images
mkdir -p "$D" "$IMG"
[ -n "${GALLERY_WORK:-}" ] || trap 'rm -rf "$D"' EXIT

# The frames: the rest tank at t = 1 s (make-gallery.sh's dump: 4000 particles, a frame every
# 0.5 s), the 10k dam break's run-up on the far wall (a frame every 0.05 s), the drop's
# splash (make-gallery.sh's dump: 4000 particles, 60 Hz).
[ -f "$D/rest-tank.bcd" ] || "$BIN/blobcast-sim" --scene docs/gallery-rest-tank.json \
    --no-ring --record "$D/rest-tank.bcd" --until 2 --particles 4000 --quiet
[ -f "$D/dambreak10k-runup.bcd" ] || "$BIN/blobcast-sim" --scene dambreak --particles 10000 \
    --no-ring --record "$D/dambreak10k-runup.bcd" --until 0.85 --publish-hz 20 --threads 2 \
    --neighbors grid --quiet
# for the regions' pictures: the main job's resolution (8000 particles) and 2000, a frame
# every 0.025 s (bench/thin_sheet_scan.sh's dumps, to 0.75 s)
for n in 8000 2000; do
    [ -f "$D/dambreak$n-runup.bcd" ] || "$BIN/blobcast-sim" --scene dambreak --particles $n \
        --no-ring --record "$D/dambreak$n-runup.bcd" --until 0.75 --publish-hz 40 --threads 1 \
        --neighbors grid --quiet
done
[ -f "$D/drop.bcd" ] || "$BIN/blobcast-sim" --scene drop --no-ring --record "$D/drop.bcd" \
    --until 0.4 --particles 4000 --quiet

pair() { # pair NAME DUMP FRAME EYE AT FOV UP [RECT]: NAME-iso.png, NAME-aniso.png
    name=$1; dump=$2; k=$3; eye=$4; at=$5; fov=$6; up=$7; rect=${8:-}
    for s in iso aniso; do
        rm -rf "$D/$name-$s"
        "$BIN/blobcast-view" --replay "$D/$dump.bcd" --from "$k" --frames 1 --size 480x360 \
            --backend egl --surface "$s" --shading normal --eye "$eye" --at "$at" --fov "$fov" \
            --up "$up" \
            --write mask --out "$D/$name-$s" --quiet
        cp "$D/$name-$s"/frame_*.png "$IMG/$name-$s.png"
        if [ -n "$rect" ]; then
            printf '%s %s: ' "$name" "$s"
            "${PYTHON:-python3}" bench/sheet_regions.py "$D/$name-$s"/mask_*.png "$rect"
        fi
    done
}
pair aniso-rest-tank rest-tank 2 0.42,0.38,0.52 0.1,0.13,0.05 45 0,1,0
pair aniso-rest-tank-top rest-tank 2 0.1,0.6,0.05 0.1,0.19,0.05 30 0,0,-1
# the far wall, from inside the tank; the sheet's region: the wall's width, above the pile
pair aniso-sheet dambreak10k-runup "${SHEET_FRAME:-11}" 0.35,0.3,0.125 1.0,0.3,0.125 50 0,1,0 \
    "${SHEET_RECT:-160,0,320,200}"
pair aniso-splash drop 20 0.25,0.35,0.85 0.25,0.12,0.15 40 0,1,0

# The thin-sheet search's pictures (docs/gallery.md, "Does the sheet stay one region?"): one
# frame drawn by the exact CPU reference with spheres and with the kernels the
# simulator published, the same view; the rectangle from the sheet's particles
# (bench/sheet_rect.py), the mask's regions coloured (bench/sheet_regions.py --colour); top
# row the normal shading, bottom row the regions; spheres left, kernels right.
regions() { # regions NAME PARTICLES FRAME EYE AT FOV XMIN,YMIN
    name=$1; dump=$D/dambreak$2-runup.bcd; k=$3; eye=$4; at=$5; fov=$6; sel=$7
    "$BIN/blobcast-ring" export "$dump" --csv --frame "$k" \
        -o "$D/$name.csv" 2>/dev/null
    rect=$("${PYTHON:-python3}" bench/sheet_rect.py "$D/$name.csv" "$eye" "$at" "$fov" 480x360 \
        "$sel" | cut -d' ' -f1)
    for s in iso frame; do
        "$BIN/blobcast-bench-aniso-shot" "$dump" "$k" "$s" "$D/$name-$s" \
            "$eye" "$at" "$fov" 480x360 >/dev/null
        printf '%s %s: ' "$name" "$s"
        "${PYTHON:-python3}" bench/sheet_regions.py "$D/$name-$s-mask.png" "$rect" \
            --colour "$D/$name-$s-regions.png"
    done
    ffmpeg -loglevel error -y -i "$D/$name-iso-normal.png" -i "$D/$name-frame-normal.png" \
        -i "$D/$name-iso-regions.png" -i "$D/$name-frame-regions.png" \
        -filter_complex "[0][1]hstack[a];[2][3]hstack[b];[a][b]vstack" "$IMG/$name.png"
}
# 8k onto the far wall (the sheet: x >= 0.9, y >= 0.15), t = 0.5 s, and the right half from
# the side (the run-up, its crest and the tongue: x >= 0.5, y >= 0.2), t = 0.7 s; 2k onto
# the wall, t = 0.725 s
regions aniso-regions-wall-8k 8000 20 0.35,0.3,0.125 1.0,0.3,0.125 50 0.9,0.15
regions aniso-regions-crest-8k 8000 28 0.6,0.3,1.6 0.6,0.3,0.125 40 0.5,0.2
regions aniso-regions-wall-2k 2000 29 0.35,0.3,0.125 1.0,0.3,0.125 50 0.9,0.15
