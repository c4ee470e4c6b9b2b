#!/bin/bash
# alternating, same binary (this branch at 08d0595, Release): read-ahead deferred (default) / early (as main) / off
cd "$(dirname "$0")/../../.." # the repository root
for round in 1 2 3 4 5 6; do
  for ra in on early off; do
    echo "=== round $round --read-ahead $ra $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
    bash bench/million.sh --bin /tmp/prep11-binA --dir /tmp/blobcast-million-0 --replay-only --frames 6 --read-ahead $ra --out /tmp/prep11-ab2-$ra-$round.md 2>&1 | grep -E 'median|load average'
    cp /tmp/blobcast-million-0/replay.csv /tmp/prep11-ab2-$ra-$round.csv
  done
done
echo "=== end $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
