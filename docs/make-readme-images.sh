#!/bin/sh
# make-readme-images.sh: re-creates the README's pictures with the commands their captions
# print. Run from the repository root after building (build/bin).
#   sh docs/make-readme-images.sh
# The other two README pictures (dambreak-speed-legend.png, dambreak-water.png) are
# gallery images: sh docs/make-gallery.sh makes them with the commands docs/gallery.md
# prints under them.
set -eu
BIN=${BIN:-build/bin}
D=${TMPDIR:-/tmp}/blobcast-readme.$$
trap 'rm -rf "$D"' EXIT
# the README's first picture: its caption's command, word for word (OUT = $D/first)
"$BIN/blobcast-view" --nodes bench/scenes/dambreak10k-sheet.csv --backend egl --size 800x450 \
    --at 0.5,0.15,0.25 --eye 1.05,0.55,1.15 --out "$D/first" --quiet
cp "$D/first/frame_00000.png" docs/images/dambreak10k.png
