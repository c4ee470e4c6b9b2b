#!/bin/bash
# alternating: R = this branch (b48c4fd) built RelWithDebInfo (the project's default, -O2 -g); R3 = the same with rc_tiles.c at -O3 (render/raycast/CMakeLists.txt)
cd "$(dirname "$0")/../../.." # the repository root
for round in 1 2 3; do
  for cfg in "R:/tmp/prep11-binR" "R3:/tmp/prep11-binR3"; do
    IFS=: read name bin <<<"$cfg"
    echo "=== round $round $name ($bin) $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
    bash bench/million.sh --bin $bin --dir /tmp/blobcast-million-0 --replay-only --frames 6 --out /tmp/prep11-ab4-$name-$round.md 2>&1 | grep -E 'median|load average'
    cp /tmp/blobcast-million-0/replay.csv /tmp/prep11-ab4-$name-$round.csv
  done
done
echo "=== end $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
