#!/bin/bash
# poster9-cmp.sh: main's viewer (MAINBIN, default /tmp/poster1/base) against this build's
# (THISBIN, default build/bin) on the same arguments, every written file compared with cmp:
# the PNGs and --write depth,normal,mask. Cases: the poster (glossy, water), the 10k and 100k
# sheets, and a replay of a 10k dam-break dump (DUMP; the fluid moves, so tiles go stale).
# Usage: poster9-cmp.sh [CASE...] (default all); prints one line per case.
mainbin=${MAINBIN:-/tmp/poster1/base}
thisbin=${THISBIN:-build/bin}
dump=${DUMP:-/tmp/poster1/db10k.dump}
root=${CMPDIR:-/tmp/poster1/cmp}
run_case() { # NAME ARGS...
    name=$1; shift
    out=$root/$name; rm -rf "$out"; mkdir -p "$out/main" "$out/this"
    LP_NUM_THREADS=2 "$mainbin/blobcast-view" --backend egl --quiet "$@" --out "$out/main" --write depth,normal,mask >/dev/null 2>&1 || echo "main failed: $name"
    LP_NUM_THREADS=2 "$thisbin/blobcast-view" --backend egl --quiet "$@" --out "$out/this" --write depth,normal,mask >/dev/null 2>&1 || echo "this failed: $name"
    same=0; diff=0
    for f in "$out"/main/*; do
        b=$(basename "$f")
        if cmp -s "$f" "$out/this/$b"; then same=$((same+1)); else diff=$((diff+1)); echo "DIFFER $name $b"; fi
    done
    echo "$name: $same same, $diff differ ($(ls "$out/this" | wc -l) files here, $(ls "$out/main" | wc -l) main's) [$*]"
}
cases=${*:-poster-glossy poster-water sheet10k-water sheet10k-glossy sheet100k-water sheet100k-glossy replay-water replay-glossy}
for c in $cases; do
    case $c in
    poster-glossy) run_case $c --nodes bench/scenes/poster100.csv --size 512x512 --shading glossy --frames 3 ;;
    poster-water) run_case $c --nodes bench/scenes/poster100.csv --size 512x512 --frames 3 ;;
    sheet10k-water) run_case $c --nodes bench/scenes/dambreak10k-sheet.csv --size 640x480 --frames 2 ;;
    sheet10k-glossy) run_case $c --nodes bench/scenes/dambreak10k-sheet.csv --size 640x480 --shading glossy --frames 2 ;;
    sheet100k-water) run_case $c --nodes bench/scenes/dambreak100k-sheet.csv --size 1280x720 --frames 2 ;;
    sheet100k-glossy) run_case $c --nodes bench/scenes/dambreak100k-sheet.csv --size 1280x720 --shading glossy --frames 2 ;;
    replay-water) run_case $c --replay "$dump" --from 2 --frames 6 --size 640x480 ;;
    replay-glossy) run_case $c --replay "$dump" --from 2 --frames 6 --size 640x480 --shading glossy ;;
    *) echo "unknown case $c" ;;
    esac
done
