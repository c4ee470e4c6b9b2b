#!/bin/sh
# run.sh NAME ARGS...: one blobcast-bench-validate run into tenth/NAME/ (CSVs), its command,
# every printed line and the load at start and end into tenth-NAME.txt (issue 22, tenth round).
# Run from the repository root: sh bench/results/issue22/tenth/run.sh NAME --only study ...
set -e
d=bench/results/issue22
name=$1
shift
mkdir -p "$d/tenth/$name"
{
    echo "== $name: blobcast-bench-validate $* (start $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg))"
    nice -n 5 ${BIN:-build/bin/blobcast-bench-validate} --out "$d/tenth/$name" "$@" 2>&1 | grep -v "Skipping data file" || true
    echo "   (end $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg))"
} >"$d/tenth-$name.txt"
rm -f "$d/tenth/$name"/*.png
