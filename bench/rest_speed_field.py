#!/usr/bin/env python3
"""rest_speed_field.py STATE.csv [TANK_X,TANK_Z]: where the still tank's fast particles are.

STATE.csv is blobcast-bench-validate --only rest --rest-state's validate-rest-state.csv (every fluid
particle's t, index, x, v, rho, p, a at 1 s, 2 s and the end, one block each). For each block
it prints the RMS speed; how far a particle's velocity is shared by its neighbours (the
correlation of v with the mean v of the particles within 1.5 spacings, and for the fastest
1 % and 10 the ratio |neighbours' mean v| / |v|: near 1 for a flow, near 0 for a particle
moving alone through still neighbours); the nearest-neighbour distance; where the fastest
1 % and 10 sit (height above the floor, depth below the highest particle, distance to the
nearest side wall, in spacings s); and the 99th percentile of the speed by depth fifth and by
distance to a side wall. The tank's footprint defaults to 0.2 x 0.1 m (the rest section's).
Needs numpy (PATH=/usr/bin:$PATH where the default python3 lacks it)."""
import sys

np = None


def blocks(path):
    text = open(path).read().strip()
    for b in text.split("\n\n\n"):
        rows = [l for l in b.strip().split("\n") if l and not l.startswith("t,")]
        if rows:
            yield np.array([[float(v) for v in l.split(",")] for l in rows])


def report(a, lx, lz):
    t, x, v = a[0, 0], a[:, 2:5], a[:, 5:8]
    n = len(a)
    s = (lx * lz * (x[:, 1].max() + 0.0) / n) ** (1.0 / 3.0)
    sp = np.linalg.norm(v, axis=1)
    side = np.minimum.reduce([x[:, 0], lx - x[:, 0], x[:, 2], lz - x[:, 2]]) / s
    top = x[:, 1].max()
    nn = np.zeros(n)
    vm = np.zeros((n, 3))
    cnt = np.zeros(n)
    for i0 in range(0, n, 500):  # in chunks: an 8k square matrix would not fit
        d2 = ((x[i0:i0 + 500, None, :] - x[None, :, :]) ** 2).sum(-1)
        own = np.arange(i0, min(i0 + 500, n))
        d2[own - i0, own] = np.inf
        nn[i0:i0 + 500] = np.sqrt(d2.min(1)) / s
        m = d2 < (1.5 * s) ** 2
        vm[i0:i0 + 500] = m @ v
        cnt[i0:i0 + 500] = m.sum(1)
    vm /= np.maximum(cnt, 1)[:, None]
    corr = (v * vm).sum() / np.sqrt((v * v).sum() * (vm * vm).sum())
    print(f"t = {t:.1f} s, {n} particles, s = {s:.5f} m: RMS speed {1e3 * np.sqrt((sp ** 2).mean()):.2f} "
          f"mm/s; corr(v, neighbours' mean v within 1.5 s) {corr:.3f}; nearest neighbour "
          f"mean {nn.mean():.3f} s, least {nn.min():.3f} s")
    order = np.argsort(-sp)
    for name, k in (("fastest 1 %", max(n // 100, 1)), ("fastest 10", 10)):
        m = np.zeros(n, bool)
        m[order[:k]] = True
        share = np.mean(np.linalg.norm(vm[m], axis=1) / np.maximum(sp[m], 1e-12))
        print(f"  {name:11s}: above the floor {np.mean(x[m, 1]) / s:5.1f} s, below the top "
              f"{np.mean(top - x[m, 1]) / s:5.1f} s, from a side wall {np.mean(side[m]):4.2f} s, "
              f"nearest {np.mean(nn[m]):.3f} s, |neighbours' mean v| / |v| {share:.2f}")
    depth = (top - x[:, 1]) / (top / 5.0)
    fifths = [1e3 * np.percentile(sp[(depth >= k) & (depth < k + 1)], 99) for k in range(5)
              if ((depth >= k) & (depth < k + 1)).any()]
    print("  99th percentile (mm/s) by depth fifth, top first:",
          " ".join(f"{p:.2f}" for p in fifths))
    bands = [(0, 1), (1, 2), (2, 3), (3, 1e9)]
    walls = [1e3 * np.percentile(sp[(side >= lo) & (side < hi)], 99) for lo, hi in bands
             if ((side >= lo) & (side < hi)).any()]
    print("  99th percentile (mm/s) by side-wall distance 0-1, 1-2, 2-3, 3+ s:",
          " ".join(f"{p:.2f}" for p in walls))


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) > 1 else 2)
    global np
    try:
        import numpy
    except ImportError:
        sys.exit("rest_speed_field.py: needs numpy")
    np = numpy
    lx, lz = 0.2, 0.1
    if len(sys.argv) > 2:
        try:
            lx, lz = map(float, sys.argv[2].split(","))
        except ValueError:
            sys.exit("rest_speed_field.py: the tank is TANK_X,TANK_Z in metres")
    try:
        found = False
        for a in blocks(sys.argv[1]):
            report(a, lx, lz)
            found = True
    except (OSError, ValueError, IndexError) as e:
        sys.exit(f"rest_speed_field.py: {sys.argv[1]}: {e}")
    if not found:
        sys.exit(f"rest_speed_field.py: {sys.argv[1]}: no particle rows")


if __name__ == "__main__":
    main()
