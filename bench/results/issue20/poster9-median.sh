#!/bin/bash
# poster9-median.sh FILE: medians over the rounds of poster9-ab.sh's lines in FILE, per
# binary, mode and kind of run (wall_ms from the plain runs; cpu_ms and its parts from the
# --breakdown runs), and the load range.
awk -F, '
/^round=/ {
    who = $2; kind = $4; mode = $6; split($3, l, "="); load[++nl] = l[2]
    for (i = 7; i <= NF; i++) {
        split($i, kv, "=")
        if (kind == "wall" && kv[1] != "wall_ms") continue
        if (kind != "wall" && kv[1] !~ /cpu/) continue
        k = who SUBSEP mode SUBSEP kv[1]; n[k]++; v[k, n[k]] = kv[2]; keys[k] = 1
    }
}
function median(k,   m, i, j, t, a) {
    m = n[k]; for (i = 1; i <= m; i++) a[i] = v[k, i]
    for (i = 2; i <= m; i++) { t = a[i]; for (j = i - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]; a[j + 1] = t }
    return m % 2 ? a[(m + 1) / 2] : (a[m / 2] + a[m / 2 + 1]) / 2
}
END {
    lo = hi = load[1]; for (i = 2; i <= nl; i++) { if (load[i] < lo) lo = load[i]; if (load[i] > hi) hi = load[i] }
    printf "load %s-%s (1-minute average at each run start)\n", lo, hi
    for (k in keys) { split(k, p, SUBSEP); printf "%s %s %s median %.2f (n=%d)\n", p[1], p[2], p[3], median(k), n[k] }
}' "$1" | sort
