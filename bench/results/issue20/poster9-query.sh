#!/bin/bash
# poster9-query.sh ROUNDS: this build's blobcast-bench-raycast (THISBIN, default build/bin)
# with and without --timer-query (every frame inside the GL timer query, as before the ninth
# round), alternating, on the poster opaque and water: per round and setting one plain run
# of 15 frames (wall) and one with --breakdown (process CPU per new frame).
rounds=${1:-5}
thisbin=${THISBIN:-build/bin}
export LP_NUM_THREADS=2
cols='{ printf "%s,%s,wall_ms=%s,fps=%s", $1, $5, $6, $7 } NF > 30 && $1 != "scene" { printf ",cpu_ms=%s,setup_cpu=%s,walk_cpu=%s,exit_cpu=%s,compose_cpu=%s", $27, $28, $30, $31, $32 } { printf "\n" }'
for i in $(seq 1 "$rounds"); do
    for who in query noquery; do
        q=; [ $who = query ] && q=--timer-query
        for bd in "" --breakdown; do
            load=$(cut -d' ' -f1 /proc/loadavg)
            "$thisbin/blobcast-bench-raycast" --poster --frames 15 --modes exact-safe,exact-safe-water $q $bd 2>/dev/null |
                grep '^poster' | awk -F, "$cols" | sed "s/^/round=$i,$who,load=$load,${bd:-wall},/"
        done
    done
done
