#!/bin/sh
# aniso_sweep.sh DUMP FRAME OUT.csv: the anisotropic kernels' parameters swept on a still
# tank (blobcast-bench-aniso flat): normals off vertical on the central 60 % of the top,
# volume of S^ > T inside the tank. "walls:" rows count the simulator's wall particles as
# neighbours, as blobcast-sim does; "aniso:" rows do not (the viewer's computed kernels).
# docs/simulator.md ("Anisotropic kernels") has the table and the choice it led to.
set -e
BIN=${BIN:-build/bin}
D=$1; K=$2; OUT=$3
set -- iso
# Yu & Turk's axes (proportional to the eigenvalues, the volume kept)
for r in 1.5 2; do
  set -- "$@" "walls:radius=$r,scale=1,power=1,ratio=4,volume=1"
done
# flatter: axes ~ (sigma/sigma1)^2, the shortest axis scale/ratio R
for sk in 1.6,4 2,4 2.5,5 3,6 3,4 2,8; do
  set -- "$@" "walls:radius=1.5,scale=${sk%,*},power=2,ratio=${sk#*,}"
done
set -- "$@" "walls:radius=2,scale=3,power=2,ratio=6" "walls:radius=1.5,scale=3,power=1,ratio=6"
set -- "$@" "walls:radius=1.5,scale=1.5,power=2,ratio=6,volume=1"
for lam in 0.5 0.9; do
  set -- "$@" "walls:radius=1.5,scale=3,power=2,ratio=6,lambda=$lam"
done
"$BIN/blobcast-bench-aniso" flat "$D" "$K" "$@" > "$OUT"
