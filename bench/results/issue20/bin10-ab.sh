#!/bin/bash
# alternating A/B: main's binaries and this build, bench/million.sh --replay-only --read-ahead off
cd "$(dirname "$0")/../../.."
tag=$1; rounds=${2:-3}
mkdir -p /tmp/bin10/ab
for r in $(seq 1 $rounds); do
  for b in main this; do
    bin=${MAINBIN:-/tmp/bin10-main}; [ $b = this ] && bin=${THISBIN:-build/bin}
    echo "== $tag round $r $b load $(cut -d' ' -f1-3 /proc/loadavg)"
    bench/million.sh --replay-only --read-ahead off --frames 6 --dir /tmp/blobcast-million-0 --bin $bin --out /tmp/bin10/ab/$tag-$r-$b.md > /dev/null 2>&1
    grep -E "^\| (median|[0-9])" /tmp/bin10/ab/$tag-$r-$b.md
  done
done
