#!/usr/bin/env bash
# bench/first_picture.sh: how long a window takes to show its first picture of a node file,
# and to close after SIGINT (what Esc does), as a user sees it.
#
#   bench/first_picture.sh [VIEWER] [NODE FILE] [--timeout S]
#
# Opens VIEWER (default build/bin/blobcast-view) on NODE FILE (default
# bench/scenes/dambreak10k-sheet.csv) in a window under xvfb-run (-ac, so that xwininfo can
# read the title), reads the title every 0.1 s until it shows a finished frame (a frame time
# above 0 ms), then sends SIGINT and times the exit. Interior culling is on by default for a
# node file in a window; before it ran off the frame path, its proof came first (issue 20).
# Prints one line: seconds to the first picture, seconds to exit, the load average.
set -euo pipefail
view=build/bin/blobcast-view
file=bench/scenes/dambreak10k-sheet.csv
limit=180
pos=0
while [ $# -gt 0 ]; do
    case "$1" in
    --timeout) limit=${2:?--timeout needs seconds}; shift 2 ;;
    -h | --help) sed -n '2,/^[^#]/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) if [ $pos = 0 ]; then view=$1; else file=$1; fi; pos=$((pos + 1)); shift ;;
    esac
done
command -v xvfb-run >/dev/null && command -v xwininfo >/dev/null ||
    { echo "first_picture.sh: needs xvfb-run and xwininfo" >&2; exit 1; }
[ -x "$view" ] && [ -f "$file" ] || { echo "first_picture.sh: no $view or $file" >&2; exit 1; }
t0=$(date +%s.%N)
xvfb-run -a -s "-screen 0 800x600x24 -ac" "$view" --nodes "$file" --size 320x240 >/dev/null 2>&1 &
xr=$!
child=
first=
while :; do
    now=$(date +%s.%N)
    [ "$(echo "$now - $t0 < $limit" | bc -l)" = 1 ] || break
    [ -n "$child" ] || child=$( (ps -o pid=,comm= --ppid "$xr" || true) |
        awk '$2 ~ /^blobcast-view/ { print $1 }')
    for d in /tmp/.X11-unix/X*; do
        if DISPLAY=:${d##*/X} xwininfo -root -tree 2>/dev/null |
            grep -o '"blobcast-view | frame [^"]*"' | grep -q 'FPS [0-9.]*[1-9][0-9.]* ms'; then
            first=$(echo "$now - $t0" | bc -l)
        fi
    done
    [ -z "$first" ] || break
    sleep 0.1
done
t1=$(date +%s.%N)
[ -z "$child" ] || kill -INT "$child" 2>/dev/null || true
wait "$xr" 2>/dev/null || true
t2=$(date +%s.%N)
printf '%s: first picture %s, exit after SIGINT %.1f s; load %s\n' "$view" \
    "$([ -n "$first" ] && printf '%.1f s' "$first" || echo "not in $limit s")" \
    "$(echo "$t2 - $t1" | bc -l)" "$(cut -d' ' -f1-3 /proc/loadavg)"
