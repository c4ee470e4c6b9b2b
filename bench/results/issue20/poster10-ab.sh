#!/bin/bash
# poster10-ab.sh: main's blobcast-bench-raycast (MAINBIN, default /tmp/poster2/base) against
# this build's (THISBIN, default build/bin), alternated in the same minutes: ROUNDS rounds
# (default 6) of --poster --breakdown with FRAMES frames each (default 15), opaque and water
# (MODES, default exact-safe,exact-safe-water; EXTRA: more bench options, e.g. --aniso).
# Prints one line per run (round, binary, row, load) with the wall ms per new frame, the
# process CPU ms per new frame and the walk's, exit's and compositing's CPU, then the
# medians per binary and row.
mainbin=${MAINBIN:-/tmp/poster2/base}
thisbin=${THISBIN:-build/bin}
rounds=${ROUNDS:-6}
frames=${FRAMES:-15}
modes=${MODES:-exact-safe,exact-safe-water}
tmp=$(mktemp -d)
run() { # ROUND NAME BIN
    load=$(cut -d' ' -f1 /proc/loadavg)
    LP_NUM_THREADS=2 "$3/blobcast-bench-raycast" --poster --breakdown --modes "$modes" \
        --frames "$frames" $EXTRA 2>/dev/null |
        awk -F, -v r="$1" -v b="$2" -v l="$load" '
            /^scene,/ { for (i = 1; i <= NF; i++) c[$i] = i; next }
            /^#/ || NF < 10 { next }
            { printf "round %s %s %s+%s load %s: new_ms %s cpu_ms %s walk_cpu %s exit_cpu %s compose_cpu %s solved %s\n",
                  r, b, $1, $5, l, $c["new_ms"], $c["cpu_ms"], $c["walk_cpu"], $c["exit_cpu"],
                  $c["compose_cpu"], $c["fragments_solved"] }'
}
for r in $(seq 1 "$rounds"); do
    if [ $((r % 2)) -eq 1 ]; then run "$r" main "$mainbin"; run "$r" this "$thisbin"
    else run "$r" this "$thisbin"; run "$r" main "$mainbin"; fi
done | tee "$tmp/rows"
echo "medians over $rounds rounds:"
PATH=/usr/bin:$PATH python3 - "$tmp/rows" <<'PY'
import sys, statistics as st
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    key = (f[3], f[2])
    vals = dict(zip(f[6::2], f[7::2]))
    rows.setdefault(key, []).append({k.rstrip(':'): float(v) for k, v in vals.items()})
for key in sorted(rows):
    rs = rows[key]
    med = {k: st.median(r[k] for r in rs) for k in rs[0]}
    print("%-28s %-4s n=%d: " % (key[0], key[1], len(rs)) + " ".join("%s %.2f" % (k, v) for k, v in med.items()))
print("this / main, paired by round (median [min, max]):")
for row in sorted({k[0] for k in rows}):
    a, b = rows.get((row, 'main'), []), rows.get((row, 'this'), [])
    out = []
    for k in ('new_ms', 'cpu_ms', 'walk_cpu', 'exit_cpu'):
        rs = [y[k] / x[k] for x, y in zip(a, b) if x[k] > 0]
        if rs:
            out.append("%s %.3f [%.2f, %.2f]" % (k, st.median(rs), min(rs), max(rs)))
    print("%-28s " % row + "  ".join(out))
PY
rm -rf "$tmp"
