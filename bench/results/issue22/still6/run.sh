#!/bin/sh
# run.sh LABEL ARGS...: one rest-tank run of blobcast-bench-validate (nice 5) into still6/LABEL/,
# its printed lines appended to still6/summary.txt with the command and the load.
set -e
here=$(dirname "$0"); label=$1; shift
out=$here/$label; mkdir -p "$out"
{
  echo "== $label: blobcast-bench-validate --only rest --no-muller $* (start $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg))"
  nice -n 5 build/bin/blobcast-bench-validate --only rest --no-muller "$@" --out "$out" 2>&1 | grep -v '^wrote'
  echo "   (end $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg))"
} | tee -a "$here/summary.txt"
