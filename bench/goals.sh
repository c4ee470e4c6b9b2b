#!/bin/sh
# bench/goals.sh: re-measures the ray caster's goals table (docs/benchmarks.md) in one run.
#
#   bench/goals.sh [--out DIR] [--frames N] [--big-frames N] [--live-frames N] [--bin DIR]
#                  [--report-only] [--sweep SUMMARY] [--note TEXT]
#
# 1. blobcast-bench-raycast on the poster's cluster (512x512, exact and brute force) and on
#    the dam-break frames bench/scenes/dambreak10k.csv and dambreak100k.csv at 640x480 and
#    1280x720, culling on and off: wall clock until the pixels are complete, a new scene
#    every frame (DIR/goals-raycast.csv; the 100k frame in a second process beside it,
#    --big-frames frames, DIR/goals-raycast-100k.csv, appended).
# 2. The README's main job: blobcast-sim on the dam break publishing into a ring (its name
#    holds this shell's pid) every 5 steps and blobcast-view on that ring, 640x480, glossy,
#    the whole tank in view (as setup.sh runs them), headless, its progress line and --stats
#    kept (DIR/goals-live.txt, DIR/goals-live.csv); the FPS is from the frame's period.
#    The three run one after the other, so that each has the machine to itself.
# 3. DIR/goals.md: the table, with this command and the machine (--report-only: only this,
#    from the CSVs already there).
# P4 (against marching cubes at equal depth error) comes from a sweep's summary
# (blobcast-bench; --sweep FILE, default DIR/sweep-summary.txt) when that file is there.
# --note TEXT goes into the table's machine line (e.g. what else ran on the machine).
set -eu

out=bench/results
frames=5
big_frames=3
live_frames=40
report_only=0
sweep=
note=
bin=build/bin
while [ $# -gt 0 ]; do
    case "$1" in
    --out) out=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --big-frames) big_frames=$2; shift 2 ;;
    --report-only) report_only=1; shift ;;
    --sweep) sweep=$2; shift 2 ;;
    --note) note=$2; shift 2 ;;
    --live-frames) live_frames=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --help)
        sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'
        exit 0 ;;
    *) echo "goals.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
for p in blobcast-bench-raycast blobcast-sim blobcast-view; do
    [ -x "$bin/$p" ] || { echo "goals.sh: $bin/$p is not built (cmake --build build)" >&2; exit 1; }
done
[ -f bench/scenes/dambreak10k.csv ] || { echo "goals.sh: run from the source tree's root" >&2; exit 1; }
mkdir -p "$out"
[ -n "$sweep" ] || sweep="$out/sweep-summary.txt"
export LP_NUM_THREADS="${LP_NUM_THREADS:-2}"
cmd="bench/goals.sh --out $out --frames $frames --big-frames $big_frames --live-frames $live_frames"

if [ "$report_only" = 0 ]; then
    echo "goals.sh: ray caster frames, then the main job, one after the other (minutes)" >&2
    "$bin/blobcast-bench-raycast" --poster --frames "$frames" \
        --scene-file bench/scenes/dambreak10k.csv --file-sizes 640x480,1280x720 \
        --modes exact-safe,exact-safe-cull,brute-safe --out "$out/goals-raycast.csv"
    "$bin/blobcast-bench-raycast" --no-builtin --frames "$big_frames" \
        --scene-file bench/scenes/dambreak100k.csv --file-sizes 640x480,1280x720 \
        --modes exact-safe --out "$out/goals-raycast-100k.csv"
    # where the 10k frame's time goes: a glFinish after every pass (so not the headline)
    "$bin/blobcast-bench-raycast" --no-builtin --frames "$frames" --breakdown \
        --scene-file bench/scenes/dambreak10k.csv --file-sizes 640x480,1280x720 \
        --modes exact-safe,exact-newton --out "$out/goals-breakdown.csv"
    ring="goals$$"
    # as setup.sh runs it: a frame every 5 steps, glossy, the whole tank in view
    "$bin/blobcast-sim" --scene dambreak --ring "$ring" --quiet --publish-every 5 &
    sim=$!
    trap 'kill -INT $sim 2>/dev/null || true; wait $sim 2>/dev/null || true' EXIT
    # the viewer's progress line goes to stderr: one line per second when not a terminal
    "$bin/blobcast-view" --ring "$ring" --backend egl --size 640x480 --frames "$live_frames" \
        --shading glossy --at 0.5,0.2,0.125 --eye 1.15,0.8,1.55 \
        --stats "$out/goals-live.csv" 2>"$out/goals-live.txt"
    kill -INT $sim 2>/dev/null || true
    wait $sim 2>/dev/null || true
    trap - EXIT
fi

machine="$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) CPUs online, \
$(sed -n 's/^# blobcast-bench-raycast, \(.*\), median.*/\1/p' "$out/goals-raycast.csv"), \
load average $(cut -d' ' -f1-3 /proc/loadavg) at the end"

awk -F, -v cmd="$cmd" -v machine="$machine" -v date="$(date -u '+%Y-%m-%d %H:%M UTC')" \
    -v note="$note" -v bd="$out/goals-breakdown.csv" -v sweep="$sweep" -v live="$out/goals-live.csv" '
function key(s, w, m) { return s "@" w "@" m }
/^#/ { next }
$1 == "scene" { for (i = 1; i <= NF; i++) col[$i] = i; next }
{
    k = key($col["scene"], $col["width"], $col["mode"])
    ms[k] = $col["new_ms"]; prep[k] = $col["new_prep_ms"]; gl[k] = $col["new_gl_ms"]
    lists[k] = $col["lists_ms"]; cull[k] = $col["cull_ms"]; same[k] = $col["same_ms"]
    timer[k] = $col["timer_query_ms"]; us[k] = $col["us_per_solved"]
    drawn[k] = $col["boxes_drawn"]; culled[k] = $col["boxes_culled"]
}
function fps(k) { return ms[k] > 0 ? 1000 / ms[k] : 0 }
END {
    p = key("poster100", 512, "exact-safe"); pb = key("poster100", 512, "brute-safe")
    a = key("dambreak10k.csv", 640, "exact-safe"); ac = key("dambreak10k.csv", 640, "exact-safe-cull")
    b = key("dambreak100k.csv", 1280, "exact-safe"); bc = key("dambreak100k.csv", 1280, "exact-safe-cull")
    a7 = key("dambreak10k.csv", 1280, "exact-safe"); b6 = key("dambreak100k.csv", 640, "exact-safe")
    printf "# Goals of the ray caster, re-measured (%s)\n\n", date
    printf "Command: `%s` (from the source tree, after `cmake --build build`).\n", cmd
    printf "Machine: %s. %s Ratios are from this one run.\n\n", machine, note
    printf "All times are wall clock from the frame'"'"'s start until its pixels are complete (glFinish), medians, a new scene every frame (the nodes move by 1e-4 R between frames, so lists, culling and uploads are rebuilt). Culling off is the viewer'"'"'s default for streamed frames.\n\n"
    printf "| # | measure | goal | measured | split |\n|---|---|---|---|---|\n"
    printf "| P1 | poster 100 nodes, 512x512 | >= 30 FPS, >= 4x brute force | %.1f FPS (%.1f ms), %.1fx brute force (%.0f ms) | prep %.1f + GL %.1f ms |\n", fps(p), ms[p], ms[pb] / ms[p], ms[pb], prep[p], gl[p]
    printf "| P2 | dam-break 10k, 640x480 | >= 15 FPS | %.3f FPS (%.0f ms); culling on %.3f FPS | prep %.1f + GL %.1f ms |\n", fps(a), ms[a], fps(ac), prep[a], gl[a]
    printf "| P3 | dam-break 100k, 1280x720 | >= 5 FPS | %.3f FPS (%.0f ms)%s | prep %.1f + GL %.1f ms |\n", fps(b), ms[b], ms[bc] ? sprintf("; culling on %.3f FPS", fps(bc)) : "", prep[b], gl[b]
    p4 = "see the sweep (not in this run)"
    while ((getline line < sweep) > 0) {
        if (line ~ /^dambreak.* bounded .*:$/) { scn = line; sub(/ bounded.*/, "", scn) }
        else if (line ~ /^[a-z]/) scn = ""
        if (scn != "" && line ~ /ray casting vs marching cubes at equal depth error/) {
            sub(/.*equal depth error: /, "", line); sub(/ over the grids.*/, "", line)
            p4 = (p4 ~ /^see/ ? "" : p4 "; ") scn " " line
        }
    }
    printf "| P4 | against marching cubes at equal depth error | >= 10x | %s (from %s) | |\n", p4, sweep
    nb = 0
    while ((getline line < bd) > 0) {
        nf = split(line, f, ",")
        if (line ~ /^#/) continue
        if (f[1] == "scene") { for (i = 1; i <= nf; i++) bcol[f[i]] = i; continue }
        if (f[bcol["width"]] != 640) continue
        m = f[bcol["mode"]]; nb++
        bwalk[m] = f[bcol["walk_ms"]]; bsolved[m] = f[bcol["fragments_solved"]]
        bline[m] = sprintf("%s: prep %.1f, set-up %.1f, candidates %.1f, walk %.1f, compositing %.1f ms (CPU %.0f ms per frame)", m, f[bcol["new_prep_ms"]], f[bcol["setup_ms"]], f[bcol["cand_ms"]], f[bcol["walk_ms"]], f[bcol["compose_ms"]], f[bcol["cpu_ms"]])
    }
    if (nb && bsolved["exact-safe"] > 0)
        printf "| frag | cost of one solved segment, 10k frame, 640x480 | <= 1 us | %.2f us: the walk pass'"'"'s wall ms over the %d segments it solved (list walk and shading included; %.2f us with Newton); %.2f us for the whole GL part | |\n", 1000 * bwalk["exact-safe"] / bsolved["exact-safe"], bsolved["exact-safe"], (bsolved["exact-newton"] > 0 ? 1000 * bwalk["exact-newton"] / bsolved["exact-newton"] : 0), us[a]
    else
        printf "| frag | GL ms per solved fragment, 10k frame, 640x480 | <= 1 us | %.2f us (an upper bound: includes rasterisation and rejected fragments) | |\n", us[a]
    printf "| P7 | 100k / 10k time, same image size | <= 4.6 | %.2f at 640x480 (%.0f / %.0f ms), %.2f at 1280x720 (%.0f / %.0f ms) | |\n", ms[b6] / ms[a], ms[b6], ms[a], ms[b] / ms[a7], ms[b], ms[a7]
    printf "| prep | CPU preparation of a new 100k frame | <= 20 ms | %.1f ms wall culling off (lists, built and uploaded with the nodes: %.1f ms)%s; CPU time of the lists: lists-llvmpipe-2core.csv | |\n", prep[b], lists[b], ms[bc] ? sprintf("; %.1f ms culling on (culling %.1f ms, %d of %d boxes culled)", prep[bc], cull[bc], culled[bc], culled[bc] + drawn[bc]) : ""
    n = 0; pc = 4   # the frame period (as the progress line), or ms_wall in older CSVs
    while ((getline line < live) > 0) {
        nf = split(line, f, ",")
        if (f[1] == "frame") { for (i = 1; i <= nf; i++) if (f[i] == "ms_period") pc = i; continue }
        if (f[1] + 0 < 2) continue   # the first frames (shader compile)
        v[++n] = f[pc]
    }
    if (n > 0) {
        for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
        med = n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
        printf "| live | the README main job, 640x480, simulator beside it | >= 10 FPS | %.3f FPS (median %.0f ms wall %s over %d frames; progress line in goals-live.txt) | |\n", 1000 / med, med, pc == 4 ? "per render" : "per frame period", n
    }
    printf "\nThe GL timer query against the wall clock (same scene again): brute force on the poster %.1f against %.1f ms; the default passes (the screen tiles) poster %.1f against %.1f ms, 10k %.1f against %.1f ms, 100k %.1f against %.1f ms. It agrees with the wall clock on some passes and not on others, so it is never reported as frame time.\n", timer[pb], same[pb], timer[p], same[p], timer[a], same[a], timer[b], same[b]
    if (nb) printf "\nWhere the 10k frame'"'"'s time goes at 640x480 (goals-breakdown.csv: a glFinish after every pass, so each part is its own wall time; medians): %s; %s.\n", bline["exact-safe"], bline["exact-newton"]
    printf "\nCulled on the dam-break frames (culling on): 10k %d of %d boxes%s.\n", culled[ac], culled[ac] + drawn[ac], ms[bc] ? sprintf(", 100k %d of %d", culled[bc], culled[bc] + drawn[bc]) : " (100k: see lists-llvmpipe-2core.csv)"
}' "$out/goals-raycast.csv" "$out/goals-raycast-100k.csv" >"$out/goals.md"
echo "goals.sh: wrote $out/goals.md" >&2
