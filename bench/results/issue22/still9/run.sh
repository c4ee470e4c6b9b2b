#!/bin/sh
# run.sh NAME ARGS...: one still-tank run of blobcast-bench-validate into still9/NAME/ (CSVs),
# its command, every printed line and the load at start and end into still9-NAME.txt.
# Run from the repository root: sh bench/results/issue22/still9/run.sh NAME --only rest ...
# ROUND=DIR puts them in DIR/NAME/ and DIR-NAME.txt instead (tenth/run.sh).
set -e
d=bench/results/issue22
round=${ROUND:-still9}
name=$1
shift
mkdir -p "$d/$round/$name"
{
    echo "== $name: blobcast-bench-validate $* (start $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg))"
    nice -n 5 ${BIN:-build/bin/blobcast-bench-validate} --out "$d/$round/$name" "$@" 2>&1 | grep -v "Skipping data file" || true
    echo "   (end $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg))"
} >"$d/$round-$name.txt"
rm -f "$d/$round/$name"/*.png
