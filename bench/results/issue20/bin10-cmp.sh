#!/bin/bash
# bin10-cmp.sh NAME ARGS...: blobcast-view with ARGS from main's build (MAINBIN, default
# /tmp/bin10-main) and from this one (THISBIN, default build/bin), each writing its PNGs and
# --write depth,normal,mask under /tmp/bin10/cmp/NAME; cmp every file of the two.
name=$1
shift
out=/tmp/bin10/cmp/$name
rm -rf "$out"
mkdir -p "$out/main" "$out/this"
"${MAINBIN:-/tmp/bin10-main}/blobcast-view" --backend egl --quiet "$@" --out "$out/main" --write depth,normal,mask
"${THISBIN:-build/bin}/blobcast-view" --backend egl --quiet "$@" --out "$out/this" --write depth,normal,mask
same=0
diff=0
for f in "$out"/main/*; do
    b=$(basename "$f")
    if cmp -s "$f" "$out/this/$b"; then same=$((same + 1)); else diff=$((diff + 1)); echo "DIFFER $b"; fi
done
echo "$name: $*: $same same, $diff differ ($(ls "$out/this" | wc -l) files here)"
