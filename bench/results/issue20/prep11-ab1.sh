#!/bin/bash
# alternating A/B of the read-ahead start: main (4fcc463, /tmp/base10-bin) vs this branch (08d0595)
cd "$(dirname "$0")/../../.." # the repository root
for round in 1 2; do
  for cfg in "main:/tmp/base10-bin:on" "defer:/tmp/prep11-binA:on" "early:/tmp/prep11-binA:early"; do
    IFS=: read name bin ra <<<"$cfg"
    echo "=== round $round $name ($bin --read-ahead $ra) $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
    /usr/bin/time -f 'viewer: %U user %S sys %e wall s' bash bench/million.sh --bin $bin --dir /tmp/blobcast-million-0 --replay-only --frames 6 --read-ahead $ra --out /tmp/prep11-ab1-$name-$round.md 2>&1 | grep -v '^$'
    cp /tmp/blobcast-million-0/replay.csv /tmp/prep11-ab1-$name-$round.csv
  done
done
echo "=== end $(date -u +%H:%M:%S) load $(cut -d' ' -f1-3 /proc/loadavg)"
