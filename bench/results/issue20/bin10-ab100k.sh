#!/bin/bash
# 100k sheet (1280x720) and 10k sheet (640x480), --frames 12 each, main and this alternating; per-piece CPU medians of frames 2..11
cd "$(dirname "$0")/../../.."
med() { sort -n | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
for r in 1 2; do for b in main this; do for sc in "100k 1280x720" "10k 640x480"; do
  set -- $sc; bin=${MAINBIN:-/tmp/bin10-main}; [ $b = this ] && bin=${THISBIN:-build/bin}
  $bin/blobcast-view --backend egl --quiet --size $2 --nodes bench/scenes/dambreak$1-sheet.csv --frames 12 --out /tmp/bin10/o100 --stats /tmp/bin10/s-$1-$b-$r.csv >/dev/null 2>&1
  line="round $r $b $1 load $(cut -d' ' -f1 /proc/loadavg):"
  for p in hash sort boxes; do
    v=$(awk -F, -v p=pcpu_$p 'NR==1{for(i=1;i<=NF;i++)c[$i]=i;next} $1>=2{print $c[p]}' /tmp/bin10/s-$1-$b-$r.csv | med)
    w=$(awk -F, -v p=prep_$p 'NR==1{for(i=1;i<=NF;i++)c[$i]=i;next} $1>=2{print $c[p]}' /tmp/bin10/s-$1-$b-$r.csv | med)
    line="$line $p $w/$v"
  done
  echo "$line"
done; done; done
