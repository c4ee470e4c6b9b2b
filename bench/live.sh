#!/bin/sh
# bench/live.sh: where the README's main job spends its time, frame by frame.
#
#   bench/live.sh [--frames N] [--out DIR] [--bin DIR] [--only NAME,NAME...] [--list]
#
# Runs the main job as setup.sh does (blobcast-sim on the dam break publishing into a ring,
# blobcast-view headless on that ring writing PNGs, 640x480), once per variant below, one
# after the other. The viewer runs with --stats and --breakdown (a glFinish after each GL
# pass, so the parts are each pass's own wall and CPU time). For each variant:
#   DIR/live-NAME.csv    the viewer's per-frame CSV (period, fetch, render, files, wait,
#                        the viewer's CPU, the GL parts)
#   DIR/live-NAME.txt    the viewer's progress lines
#   DIR/live-NAME-sim.csv the simulator's per-frame CSV
# and one row per variant in DIR/live-summary.md: medians over the frames after the first
# (the first one waits for the producer's first frame and builds everything), the
# simulator's CPU share and publish rate over the viewer's run, and the load average.
# The ring's name holds this shell's pid. --list prints the variants.
set -eu

out=bench/results
frames=12
bin=build/bin
only=
list=0
while [ $# -gt 0 ]; do
    case "$1" in
    --out) out=${2:?--out needs a folder}; shift 2 ;;
    --frames) frames=${2:?--frames needs a number}; shift 2 ;;
    --bin) bin=${2:?--bin needs a folder}; shift 2 ;;
    --only) only=${2:?--only needs names}; shift 2 ;;
    --list) list=1; shift ;;
    -h | --help) sed -n '2,/^[^#]/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "live.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
case "$frames" in '' | *[!0-9]*) echo "live.sh: --frames wants a whole number" >&2; exit 2 ;; esac
[ "$frames" -ge 3 ] || { echo "live.sh: --frames wants at least 3" >&2; exit 2; }

# name|what it is|the viewer's options (the simulator's are in sim_args below). tank: the
# camera setup.sh's main job uses, the whole tank in view (the default frames the first
# frame's fluid, a column that fills half the picture and leaves the tank's far end out)
tank="--at 0.5,0.2,0.125 --eye 1.15,0.8,1.55"
variants="readme|setup.sh before: water preset, camera on the fluid, the sim at its defaults (60 Hz, 2 threads)|
glossy|glossy preset, camera on the fluid, the sim at its defaults|--shading glossy
tank|glossy, the whole tank in view, the sim at its defaults|--shading glossy $tank
pub10|glossy, tank, the sim publishing every 10 steps|--shading glossy $tank
nice-pub10|glossy, tank, the sim at nice 10 publishing every 10 steps|--shading glossy $tank
t1-pub10|glossy, tank, the sim on 1 thread publishing every 10 steps|--shading glossy $tank
pub5|glossy, tank, the sim publishing every 5 steps (setup.sh now)|--shading glossy $tank
nice-pub5|glossy, tank, the sim at nice 10 publishing every 5 steps|--shading glossy $tank
"
sim_args() {
    case "$1" in
    pub10) echo "$bin/blobcast-sim --scene dambreak --publish-every 10" ;;
    nice-pub10) echo "nice -n 10 $bin/blobcast-sim --scene dambreak --publish-every 10" ;;
    t1-pub10) echo "$bin/blobcast-sim --scene dambreak --threads 1 --publish-every 10" ;;
    pub5) echo "$bin/blobcast-sim --scene dambreak --publish-every 5" ;;
    nice-pub5) echo "nice -n 10 $bin/blobcast-sim --scene dambreak --publish-every 5" ;;
    *) echo "$bin/blobcast-sim --scene dambreak" ;;
    esac
}

if [ "$list" = 1 ]; then
    printf '%s' "$variants" | while IFS='|' read -r name what vargs; do
        printf '%-10s %s\n           sim: %s\n           view: %s\n' "$name" "$what" \
            "$(sim_args "$name")" "${vargs:-(defaults)}"
    done
    exit 0
fi
for p in blobcast-sim blobcast-view; do
    [ -x "$bin/$p" ] || { echo "live.sh: $bin/$p is not built (cmake --build build)" >&2; exit 1; }
done
mkdir -p "$out"
export LP_NUM_THREADS="${LP_NUM_THREADS:-2}"
summary="$out/live-summary.md"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/blobcast-live.XXXXXX")
sim=
cleanup() {
    [ -z "$sim" ] || { kill -INT "$sim" 2>/dev/null || true; wait "$sim" 2>/dev/null || true; }
    rm -rf "$tmp"
}
trap cleanup EXIT

# utime + stime of a process, in clock ticks (fields 14 and 15 of /proc/PID/stat, counted
# after the command name's closing parenthesis, which may hold spaces)
cpu_ticks() { sed 's/.*) //' "/proc/$1/stat" | awk '{ print $12 + $13 }'; }
hz=$(getconf CLK_TCK)

{
    echo "# The README's main job, frame by frame ($(date -u '+%Y-%m-%d %H:%M UTC'))"
    echo
    echo "Command: \`bench/live.sh --frames $frames${only:+ --only $only}\`, LP_NUM_THREADS=$LP_NUM_THREADS."
    echo "Machine: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) CPUs online, load average $(cut -d' ' -f1-3 /proc/loadavg) at the start."
    echo
    echo "Medians over frames 2..$frames (ms per frame; period = one frame's files written to the next's, so 1000/period is the frame rate; render = wall until the pixels are complete; wait = the rest, mostly waiting for the producer; view CPU = the viewer's CPU over the period, all threads; cast/walk/exit/compose = CPU ms of each GL pass). Sim: its CPU over the viewer's run as a share of one core, and the frames it published per second."
    echo
    echo "| variant | FPS | period | render | prep | GL | write | wait | view CPU | cast | walk | exit | compose | sim CPU | sim frames/s | load at end |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
} >"$summary"

printf '%s' "$variants" | while IFS='|' read -r name what vargs; do
    [ -n "$name" ] || continue
    case ",$only," in ",," | *",$name,"*) ;; *) continue ;; esac
    echo "live.sh: $name: $what" >&2
    ring="live$$"
    # shellcheck disable=SC2046
    $(sim_args "$name") --ring "$ring" --quiet --stats "$out/live-$name-sim.csv" &
    sim=$!
    sleep 0.5
    c0=$(cpu_ticks "$sim")
    t0=$(date +%s.%N)
    # shellcheck disable=SC2086
    "$bin/blobcast-view" --ring "$ring" --backend egl --size 640x480 --frames "$frames" \
        --out "$tmp/$name" --stats "$out/live-$name.csv" --breakdown $vargs \
        2>"$out/live-$name.txt" || echo "live.sh: $name: the viewer failed (see live-$name.txt)" >&2
    c1=$(cpu_ticks "$sim")
    t1=$(date +%s.%N)
    kill -INT "$sim" 2>/dev/null || true
    wait "$sim" 2>/dev/null || true
    sim=
    sim_share=$(awk -v a="$c0" -v b="$c1" -v hz="$hz" -v t0="$t0" -v t1="$t1" \
        'BEGIN { printf "%.0f %%", 100 * (b - a) / hz / (t1 - t0) }')
    # frames the sim published while the viewer ran: its stats lines' wall_s column
    sim_rate=$(awk -F, \
        'NR > 1 { n++; last = $4 } END { printf "%.2f", (n > 1 && last > 0) ? (n - 1) / last : 0 }' \
        "$out/live-$name-sim.csv")
    awk -F, -v name="$name" -v share="$sim_share" -v rate="$sim_rate" \
        -v load="$(cut -d' ' -f1-3 /proc/loadavg)" '
    function med(col,   n, i, j, t, v) {
        n = 0
        for (i = 2; i <= rows; i++) v[++n] = val[i, col]
        for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
        return n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
    }
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    { rows++; for (c in col) val[rows, c] = $col[c] }
    END {
        p = med("ms_period")
        printf "| %s | %.2f | %.0f | %.0f | %.1f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.1f | %s | %s | %s |\n", name, 1000 / p, p, med("ms_wall"), med("ms_prep"), med("ms_gl"), med("ms_out"), med("ms_wait"), med("cpu_ms"), med("cpu_cast"), med("cpu_walk"), med("cpu_exit"), med("cpu_compose"), share, rate, load
    }' "$out/live-$name.csv" >>"$summary"
done
{
    echo
    echo "Variants:"
    echo
    printf '%s' "$variants" | while IFS='|' read -r name what vargs; do
        [ -n "$name" ] || continue
        case ",$only," in ",," | *",$name,"*) ;; *) continue ;; esac
        echo "- \`$name\`: $what; \`$(sim_args "$name" | sed "s|$bin/||")\`, viewer options \`${vargs:-(none)}\`"
    done
} >>"$summary"
echo "live.sh: wrote $summary" >&2
