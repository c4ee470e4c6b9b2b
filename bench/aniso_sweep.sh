#!/bin/sh
# aniso_sweep.sh DUMP FRAME OUT.csv: the anisotropic kernels' parameters swept on a still
# tank (blobcast-bench-aniso flat): normals off vertical on the central 60 % of the top,
# volume of S^ > T inside the tank. docs/simulator.md ("Anisotropic kernels") has the table
# and the choice it led to. About a minute of CPU per 10 rows at 4000 particles.
set -e
BIN=${BIN:-build/bin}
D=$1; K=$2; OUT=$3
set -- iso
# Yu & Turk's axes (proportional to the eigenvalues, the volume kept), two radii
for r in 1.5 2; do
  set -- "$@" "aniso:radius=$r,scale=1,power=1,ratio=4,volume=1"
done
# flatter: axes ~ (sigma/sigma1)^2, the shortest axis scale/ratio R
for r in 1.5 2; do
  for sk in 1.6,4 2,4 2.5,5 3,6 2,8 3,8; do
    set -- "$@" "aniso:radius=$r,scale=${sk%,*},power=2,ratio=${sk#*,}"
  done
done
# the same, volume kept
for sk in 1,4 1.25,4 1.5,6; do
  set -- "$@" "aniso:radius=1.5,scale=${sk%,*},power=2,ratio=${sk#*,},volume=1"
done
# power and centre smoothing around the flatter kernels
for p in 1 3; do
  set -- "$@" "aniso:radius=2,scale=3,power=$p,ratio=6"
done
for lam in 0.3 0.6 0.9; do
  set -- "$@" "aniso:radius=2,scale=3,power=2,ratio=6,lambda=$lam"
done
"$BIN/blobcast-bench-aniso" flat "$D" "$K" "$@" > "$OUT"
