#!/bin/sh
# thin_sheet_scan.sh DUMP VIEW OUT.csv FRAME...: the thin-sheet search of issue 19 ("the sheet
# along the far wall is one connected region of the mask where the isotropic surface breaks
# into beads"), with the counting rectangle chosen from the particle positions of each frame
# (bench/sheet_rect.py), not from a picture. Each frame of a dambreak dump is drawn by the
# exact CPU reference (blobcast-bench-aniso-shot, 480x360) three times, the same view: spheres
# (iso), the kernels the simulator published (frame) and the kernels computed from the fluid
# nodes alone, as the viewer does for frames without them (aniso, default parameters); the
# mask's 4-connected regions (>= 20 px) and holes (>= 4 px) inside the rectangle are counted
# by bench/sheet_regions.py. VIEW:
#   wall   from inside the tank onto the far wall (the gallery's: eye 0.35,0.3,0.125 at
#          1.0,0.3,0.125, FOV 50); the sheet: nodes with x >= 0.9, y >= 0.15
#   side   along the wall, across the tank's width (eye 0.9,0.35,1.2 at 0.9,0.35,0.125,
#          FOV 30); the same nodes
#   tank   the right half from the side (eye 0.6,0.3,1.6 at 0.6,0.3,0.125, FOV 40); the
#          run-up, its crest and the tongue falling back: nodes with x >= 0.5, y >= 0.2
# SEL=XMIN,YMIN replaces the view's node selection. Appends one CSV row per frame and surface
# (the header when OUT.csv is new) and prints them.
#   sh bench/thin_sheet_scan.sh run.bcd wall bench/results/issue19/scan-8k.csv 18 20 22
set -eu
BIN=${BIN:-build/bin}
PY=${PYTHON:-python3} # a python3 with numpy (Debian's /usr/bin/python3 with python3-numpy)
[ $# -ge 4 ] || { echo "usage: thin_sheet_scan.sh DUMP wall|side|tank OUT.csv FRAME..." >&2; exit 2; }
dump=$1; view=$2; out=$3; shift 3
case $view in
wall) eye=0.35,0.3,0.125; at=1.0,0.3,0.125; fov=50; sel=0.9,0.15 ;;
side) eye=0.9,0.35,1.2; at=0.9,0.35,0.125; fov=30; sel=0.9,0.15 ;;
tank) eye=0.6,0.3,1.6; at=0.6,0.3,0.125; fov=40; sel=0.5,0.2 ;;
*) echo "thin_sheet_scan.sh: view '$view' is not wall, side or tank" >&2; exit 2 ;;
esac
sel=${SEL:-$sel}
[ -r "$dump" ] || { echo "thin_sheet_scan.sh: cannot read $dump" >&2; exit 1; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/thin-sheet-scan.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$(dirname "$out")"
[ -s "$out" ] || echo "dump,frame,time_s,view,sheet_nodes,rect_x0,rect_y0,rect_x1,rect_y1,surface,hits,regions,holes,largest_regions,largest_holes" >"$out"
for k in "$@"; do
    "$BIN/blobcast-ring" export "$dump" --csv --frame "$k" -o "$tmp/f.csv" 2>/dev/null
    time=$(awk -F, 'NR == 2 { print $2; exit }' "$tmp/f.csv")
    set -- $("$PY" bench/sheet_rect.py "$tmp/f.csv" "$eye" "$at" "$fov" 480x360 "$sel")
    rect=$1 nodes=$2
    [ "$rect" != - ] || continue # no sheet in this frame
    for s in iso frame aniso; do
        "$BIN/blobcast-bench-aniso-shot" "$dump" "$k" "$s" "$tmp/s" "$eye" "$at" "$fov" 480x360 \
            >/dev/null
        # "rect R hits H regions>=20px N (all M) largest A B .. holes>=4px K C D .." (fields 1..)
        "$PY" bench/sheet_regions.py "$tmp/s-mask.png" "$rect" | awk -v d="$(basename "$dump")" \
            -v k="$k" -v t="$time" -v v="$view" -v n="$nodes" -v r="$rect" -v s="$s" '{
                big = ""; holes = ""; i = 10
                while ($i != "holes>=4px" && i <= NF) { big = big (big == "" ? "" : " ") $i; i++ }
                nh = $(i + 1); i += 2
                while (i <= NF) { holes = holes (holes == "" ? "" : " ") $i; i++ }
                printf "%s,%d,%.3f,%s,%d,%s,%s,%d,%d,%d,%s,%s\n", d, k, t, v, n, r, s, $4, $6,
                    nh, big, holes
            }' | tee -a "$out"
    done
done
