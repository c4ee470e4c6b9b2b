#!/usr/bin/env bash
# prep11-cmp.sh MAINBIN THISBIN OUTDIR: the tenth round's pictures (read-ahead started after
# the preparation, the guess on its own thread) against main's build, file by file (cmp),
# both with the viewer's defaults (lists on demand): the 1M replay (3 frames, 1280x720), the
# 100k and 10k replays (4 frames), the 100k and 10k sheets, the 10k run-up and the poster.
# The replays need their dumps: M1 (default /tmp/blobcast-million-0/million.dump), D100K, D10K.
set -euo pipefail
main=${1:?main bin folder}; this=${2:?this bin folder}; out=${3:?out folder}
m1=${M1:-/tmp/blobcast-million-0/million.dump}; d100k=${D100K:?a 100k dump}; d10k=${D10K:?a 10k dump}
w=(--backend egl --quiet --write depth,normal,mask)
run() { # name main|this args...: writes out/name-which/ and its --stats
    local name=$1 which=$2; shift 2
    local bin=$main
    [ "$which" = this ] && bin=$this
    rm -rf "$out/$name-$which"; mkdir -p "$out/$name-$which"
    "$bin/blobcast-view" "${w[@]}" "$@" --out "$out/$name-$which" --stats "$out/$name-$which.csv"
}
for which in main this; do
    run m1 $which --replay "$m1" --frames 3 --size 1280x720
    run r100k $which --replay "$d100k" --frames 4 --size 1280x720
    run r10k $which --replay "$d10k" --frames 4 --size 640x480
    run s100k $which --nodes bench/scenes/dambreak100k-sheet.csv --size 1280x720
    run s10k $which --nodes bench/scenes/dambreak10k-sheet.csv --size 640x480
    run u10k $which --nodes bench/scenes/dambreak10k-runup.csv --size 640x480
    run poster $which --nodes bench/scenes/poster100.csv --size 512x512
done
same=0; differ=0
for d in "$out"/*-main; do
    name=$(basename "$d" -main)
    for f in "$d"/*; do
        g="$out/$name-this/$(basename "$f")"
        if cmp -s "$f" "$g"; then same=$((same + 1)); else differ=$((differ + 1)); echo "DIFFER: $name/$(basename "$f")"; fi
    done
    awk -F, -v n="$name" 'NR==1{for(i=1;i<=NF;i++)c[$i]=i;next}{printf "%s frame %s: list_entries %s demand_rounds %s demand_added %s\n", n, $1, $c["list_entries"], $c["demand_rounds"], $c["demand_added"]}' "$out/$name-this.csv"
done
echo "same files: $same, differing: $differ"
