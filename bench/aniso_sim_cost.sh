#!/bin/sh
# aniso_sim_cost.sh [PARTICLES] [STEPS]: the simulator's cost with and without the "aniso"
# field (published at the scene's rate into a ring nobody reads), alternating runs; CPU
# seconds (user + sys, both threads) and wall seconds per run, as /usr/bin/time reports them.
BIN=${BIN:-build/bin}
N=${1:-10000}; S=${2:-400}
for rep in 1 2; do
  for f in velocity,density,pressure velocity,density,pressure,aniso; do
    /usr/bin/time -f "$f,%U,%S,%e" "$BIN/blobcast-sim" --scene dambreak --particles "$N" \
      --steps "$S" --ring "aniso-cost-$$" --fields "$f" --threads 2 --quiet 2>&1 | tail -1
  done
done
