#!/bin/bash
# poster9-sheet.sh ROUNDS: main's blobcast-bench-raycast (MAINBIN, default /tmp/poster1/base)
# and this build's (THISBIN, default build/bin) alternating on the 10k sheet
# (bench/scenes/dambreak10k-sheet.csv) at 640x480 and 1280x720, opaque and water, 5 new
# frames each with --breakdown: process CPU per new frame (cpu_ms) and the set-up's CPU.
rounds=${1:-3}
mainbin=${MAINBIN:-/tmp/poster1/base}
thisbin=${THISBIN:-build/bin}
export LP_NUM_THREADS=2
for i in $(seq 1 "$rounds"); do
    for who in main this; do
        b=$mainbin; [ $who = this ] && b=$thisbin
        load=$(cut -d' ' -f1 /proc/loadavg)
        "$b/blobcast-bench-raycast" --no-builtin --scene-file bench/scenes/dambreak10k-sheet.csv \
            --file-sizes 640x480,1280x720 --frames 5 --modes exact-safe,exact-safe-water --breakdown 2>/dev/null |
            awk -F, -v p="round=$i,$who,load=$load,--breakdown" '$1 ~ /sheet/ { printf "%s,%s,%sx%s,%s,wall_ms=%s,cpu_ms=%s,setup_cpu=%s,walk_cpu=%s,exit_cpu=%s,compose_cpu=%s\n", p, $1, $3, $4, $5, $6, $27, $28, $30, $31, $32 }'
    done
done
