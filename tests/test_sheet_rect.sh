#!/bin/sh
# test_sheet_rect.sh BIN SRC PYTHON: bench/sheet_rect.py's rectangle (the thin-sheet scan's,
# chosen from the particle positions) against what the exact CPU reference draws. A few
# scattered nodes "on the far wall" (x >= 0.9, y >= 0.15) and others outside that box; the
# rectangle computed from the whole frame must hold every pixel that the wall's nodes alone
# draw, and be tight: moved in by 3 pixels on any side it loses some of them. Both the
# gallery's view onto the wall and the side view along it; and that blobcast-bench-aniso-shot
# clips to the domain by default. Exit 0 pass, 1 fail.
set -eu
BIN=$1 SRC=$2 PY=$3
t=$(mktemp -d "${TMPDIR:-/tmp}/test-sheet-rect.XXXXXX")
trap 'rm -rf "$t"' EXIT
fail=0
# frame,time,x,y,z,radius: the wall's nodes first, then those the selection leaves out
cat >"$t/all.csv" <<'EOF'
frame,time,x,y,z,radius
0,0.5,0.97,0.22,0.05,0.03
0,0.5,0.93,0.41,0.19,0.03
0,0.5,0.99,0.55,0.11,0.03
0,0.5,0.91,0.30,0.23,0.03
0,0.5,0.985,0.16,0.02,0.03
0,0.5,0.60,0.40,0.12,0.03
0,0.5,0.95,0.05,0.12,0.03
0,0.5,0.50,0.10,0.02,0.03
EOF
head -6 "$t/all.csv" >"$t/wall.csv"
for f in all wall; do
    "$BIN/blobcast-ring" import "$t/$f.csv" -o "$t/$f.bcd" --threshold 0.4 \
        --domain 0,0,0,1,0.6,0.25 >/dev/null 2>&1
done
"$BIN/blobcast-ring" export "$t/all.bcd" --csv --frame 0 -o "$t/frame.csv" 2>/dev/null
check() { # check NAME EYE AT FOV
    rect=$("$PY" "$SRC/bench/sheet_rect.py" "$t/frame.csv" "$2" "$3" "$4" 480x360 | cut -d' ' -f1)
    # unclipped: the rectangle bounds the nodes' spheres, and the far wall's nodes reach
    # through the domain's wall (clipped, the mask lies inside it, and it is not tight)
    "$BIN/blobcast-bench-aniso-shot" "$t/wall.bcd" 0 iso "$t/s" "$2" "$3" "$4" 480x360 \
        --clip none >/dev/null
    hits() { "$PY" "$SRC/bench/sheet_regions.py" "$t/s-mask.png" "$1" | awk '{ print $4 }'; }
    all=$(hits 0,0,480,360)
    inside=$(hits "$rect")
    echo "$1: rect $rect, the wall's nodes draw $all pixels, $inside inside it"
    if [ "$all" -lt 100 ] || [ "$inside" != "$all" ]; then
        echo "FAIL $1: the rectangle does not hold the wall's nodes"
        fail=1
    fi
    echo "$rect" | tr , ' ' | {
        read -r x0 y0 x1 y1
        for r in $((x0 + 3)),$y0,$x1,$y1 $x0,$((y0 + 3)),$x1,$y1 $x0,$y0,$((x1 - 3)),$y1 \
            $x0,$y0,$x1,$((y1 - 3)); do
            if [ "$(hits "$r")" -ge "$all" ]; then
                echo "FAIL $1: $r, 3 pixels inside, still holds all $all pixels: not tight"
                exit 1
            fi
        done
    } || fail=1
}
check wall 0.35,0.3,0.125 1.0,0.3,0.125 50
check side 0.9,0.35,1.2 0.9,0.35,0.125 30
# The tool's default clip (--clip tank, as blobcast-view): the far wall's nodes reach through
# the domain's x = 1 and z = 0 faces, so clipped they draw fewer pixels (the last check's
# s-mask.png is this view unclipped).
"$BIN/blobcast-bench-aniso-shot" "$t/wall.bcd" 0 iso "$t/c" 0.9,0.35,1.2 0.9,0.35,0.125 30 \
    480x360 >/dev/null
none=$("$PY" "$SRC/bench/sheet_regions.py" "$t/s-mask.png" 0,0,480,360 | awk '{ print $4 }')
tank=$("$PY" "$SRC/bench/sheet_regions.py" "$t/c-mask.png" 0,0,480,360 | awk '{ print $4 }')
echo "side, clipped to the domain: $tank pixels, unclipped $none"
if [ "$tank" -ge "$none" ] || [ "$tank" -lt 100 ]; then
    echo "FAIL clip: the default clip should draw fewer pixels than --clip none (some)"
    fail=1
fi
[ $fail = 0 ] && echo "sheet_rect.py: rectangles hold and are tight"
exit $fail
