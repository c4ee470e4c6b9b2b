#!/bin/bash
# alternating: B = b48c4fd (read-ahead after the prep, guess thread, split count) with --read-ahead on / early / off; A = 08d0595 (read-ahead after the prep, guess inline) on
cd "$(dirname "$0")/../../.." # the repository root
for round in 1 2 3 4; do
  for cfg in "B-on:/tmp/prep11-binB:on" "B-early:/tmp/prep11-binB:early" "A-on:/tmp/prep11-binA:on" "B-off:/tmp/prep11-binB:off"; do
    IFS=: read name bin ra <<<"$cfg"
    echo "=== round $round $name ($bin --read-ahead $ra) $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
    bash bench/million.sh --bin $bin --dir /tmp/blobcast-million-0 --replay-only --frames 6 --read-ahead $ra --out /tmp/prep11-ab3-$name-$round.md 2>&1 | grep -E 'median|load average'
    cp /tmp/blobcast-million-0/replay.csv /tmp/prep11-ab3-$name-$round.csv
  done
done
echo "=== end $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
