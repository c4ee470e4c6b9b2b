#!/bin/bash
# poster9-ab.sh ROUNDS: main's blobcast-bench-raycast (MAINBIN, default /tmp/poster1/base) and
# this build's (THISBIN, default build/bin), alternating in the same minutes, on the poster
# (512x512) opaque (exact-safe) and in the default look (exact-safe-water), as goals.sh runs
# it (--poster, a new scene every frame, LP_NUM_THREADS=2): per round and binary one run of
# 15 frames for the wall clock (new_ms) and one with --breakdown for the process CPU per new
# frame (cpu_ms, with the parts' CPU). Prints one line per run, with the load at its start.
rounds=${1:-5}
mainbin=${MAINBIN:-/tmp/poster1/base}
thisbin=${THISBIN:-build/bin}
export LP_NUM_THREADS=2
cols='{ printf "%s,%s,wall_ms=%s,fps=%s", $1, $5, $6, $7 } NF > 30 && $1 != "scene" { printf ",cpu_ms=%s,setup_cpu=%s,walk_cpu=%s,exit_cpu=%s,compose_cpu=%s", $27, $28, $30, $31, $32 } { printf "\n" }'
for i in $(seq 1 "$rounds"); do
    for who in main this; do
        b=$mainbin; [ $who = this ] && b=$thisbin
        for bd in "" --breakdown; do
            load=$(cut -d' ' -f1 /proc/loadavg)
            "$b/blobcast-bench-raycast" --poster --frames 15 --modes exact-safe,exact-safe-water $bd 2>/dev/null |
                grep '^poster' | awk -F, "$cols" | sed "s/^/round=$i,$who,load=$load,${bd:-wall},/"
        done
    done
done
