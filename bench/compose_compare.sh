#!/bin/sh
# bench/compose_compare.sh: are two viewers' pictures the same, byte for byte?
#
#   bench/compose_compare.sh OLD_VIEW NEW_VIEW [--bin DIR]
#
# Renders the same matrix of looks with two blobcast-view executables (say, one built
# before a change to the compositing pass and one after) and compares every PNG with cmp:
# the five presets with and without the scene, on a node file (a floor, no tank), on dam
# break frames (the tank) and on poster frames (the tank and an obstacle sphere), plus the
# legend at two sizes and the water preset at 640x480. The dumps come from blobcast-sim in
# DIR (default build/bin), written to a temporary folder. Exit 0 when every image is the
# same, 1 when one differs or is missing (named on stderr). Viewers built before the
# viewer's frames used libpng's fast mode (view_img_write_png_rgba_fast) write other bytes for
# the same pixels: compare two builds from the same side of that change.
set -eu
case "${1:-}" in -h | --help) sed -n '2,/^[^#]/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;; esac
[ $# -ge 2 ] || { sed -n '2,/^[^#]/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 2; }
old=$1 new=$2
shift 2
bin=build/bin
while [ $# -gt 0 ]; do
    case "$1" in
    --bin) bin=${2:?--bin needs a folder}; shift 2 ;;
    *) echo "compose_compare.sh: unknown option '$1'" >&2; exit 2 ;;
    esac
done
for v in "$old" "$new" "$bin/blobcast-sim"; do
    [ -x "$v" ] || { echo "compose_compare.sh: $v is not an executable" >&2; exit 2; }
done
[ -f bench/scenes/dambreak10k-sheet.csv ] || { echo "compose_compare.sh: run from the source tree's root" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/blobcast-compose.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
export LP_NUM_THREADS="${LP_NUM_THREADS:-2}"
"$bin/blobcast-sim" --scene poster --no-ring --steps 60 --publish-every 20 --record "$tmp/poster.bcd" --quiet
"$bin/blobcast-sim" --scene dambreak --no-ring --steps 30 --publish-every 10 --record "$tmp/db.bcd" --quiet

render() { # VIEW OUT
    v=$1 o=$2
    for sh in water glossy flat attr normal; do
        for sc in scene noscene; do
            x=""
            [ "$sc" = noscene ] && x=--no-scene
            "$v" --nodes bench/scenes/dambreak10k-sheet.csv --backend egl --size 200x150 --shading $sh $x --out "$o/n-$sh-$sc" --quiet
            "$v" --replay "$tmp/db.bcd" --backend egl --size 200x150 --shading $sh $x --out "$o/d-$sh-$sc" --quiet
            "$v" --replay "$tmp/poster.bcd" --backend egl --size 160x160 --shading $sh $x --out "$o/p-$sh-$sc" --quiet
        done
    done
    "$v" --nodes bench/scenes/dambreak10k-sheet.csv --backend egl --size 200x150 --shading attr --legend --out "$o/n-attr-legend" --quiet
    "$v" --replay "$tmp/db.bcd" --backend egl --size 640x480 --shading attr --legend --out "$o/d-attr-legend" --quiet
    "$v" --replay "$tmp/db.bcd" --backend egl --size 640x480 --shading water --out "$o/d-water-big" --quiet
}
render "$old" "$tmp/old"
render "$new" "$tmp/new"
n=0 bad=0
for f in $(cd "$tmp/old" && find . -name '*.png' | sort); do
    n=$((n + 1))
    cmp -s "$tmp/old/$f" "$tmp/new/$f" || { echo "compose_compare.sh: $f differs or is missing" >&2; bad=$((bad + 1)); }
done
extra=$( (cd "$tmp/new" && find . -name '*.png' | wc -l) )
[ "$extra" -eq "$n" ] || { echo "compose_compare.sh: $n images from the old viewer, $extra from the new" >&2; bad=$((bad + 1)); }
echo "compose_compare.sh: $n images, $bad differ"
[ "$bad" -eq 0 ]
