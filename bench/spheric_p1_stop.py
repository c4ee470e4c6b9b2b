#!/usr/bin/env python3
"""spheric_p1_stop.py FILE...: how the water at P1 is stopped in SPHERIC Test 2 records (the
CSVs of blobcast-bench-validate --only spheric2, or the experiment's data file), read with
spheric_p1_impact.py's loader. Per file:
  arrival        the first sample of P1 above 1000 Pa;
  first max      the top of P1's first rise after it: the first sample followed by a lower one
                 that is above half P1's largest value in the 40 ms after the arrival;
  rise           the time from the arrival to the first max;
  impulse        the integral of P1 (trapezoids) from the arrival over 10, 20, 40 and 80 ms;
and, where the CSV has U1 (the fluid's speed toward the face at P1's point) and its header
gives h ("h 0.1042 m"):
  U1 max         U1's largest value from 20 ms before the arrival to the first max;
  rise / (h/U)   the rise over the time the arriving water takes to cross the kernel's support;
  decel          the largest fall of U1 per second over any 4 ms window from 5 ms before the
                 arrival to 5 ms after the first max;
  L              first max / (rho0 decel), rho0 = 1000: the length of water whose stopping at
                 that deceleration the first max would balance (dp/dx = -rho a);
and the front's shape 0.17 m before the box: the times H2 (the 11th column in both kinds of
file) first reaches 0.02, 0.04, 0.06 and 0.08 m (linear between samples), and the time from
0.02 to 0.08 m.
Standard library only. docs/validation-spheric2-impact.md uses it."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spheric_p1_impact import load  # noqa: E402


def header_h(path):
    with open(path) as f:
        for line in f:
            if line.startswith("#") and " h " in line and " m," in line:
                return float(line.split(" h ")[1].split()[0])
            if not line.startswith("#"):
                return None
    return None


def integral(t, p, t0, t1):
    s = 0.0
    for i in range(1, len(t)):
        a, b = t[i - 1], t[i]
        if b <= t0 or a >= t1 or b <= a:
            continue
        aa, bb = max(a, t0), min(b, t1)
        pa = p[i - 1] + (p[i] - p[i - 1]) * (aa - a) / (b - a)
        pb = p[i - 1] + (p[i] - p[i - 1]) * (bb - a) / (b - a)
        s += 0.5 * (pa + pb) * (bb - aa)
    return s


def h2_front(path):
    t, h = [], []
    with open(path) as f:
        for line in f:
            if not line.strip() or line[0] in "#t":
                continue
            a = line.replace(",", " ").split()
            t.append(float(a[0]))
            h.append(float(a[10]))
    out = []
    for lev in (0.02, 0.04, 0.06, 0.08):
        x = float("nan")
        for i in range(1, len(t)):
            if h[i - 1] < lev <= h[i] and t[i] > t[i - 1]:
                x = t[i - 1] + (lev - h[i - 1]) * (t[i] - t[i - 1]) / (h[i] - h[i - 1])
                break
        out.append(x)
    return out


def stop(path):
    t, p, u, _ = load(path)
    keep = [0] + [i for i in range(1, len(t)) if t[i] > t[i - 1]]  # repeated rows once
    t, p = [t[i] for i in keep], [p[i] for i in keep]
    u = [u[i] for i in keep] if u else None
    ia = next((i for i, v in enumerate(p) if v > 1000.0), None)
    if ia is None:
        return f"{path}: P1 never exceeds 1000 Pa"
    top = max(v for x, v in zip(t, p) if t[ia] <= x <= t[ia] + 0.040)
    im = ia  # the first local maximum above half the top (the raw experiment is noisy)
    while im + 1 < len(p) and (p[im + 1] >= p[im] or p[im] < 0.5 * top):
        im += 1
    imp = [integral(t, p, t[ia], t[ia] + w) for w in (0.010, 0.020, 0.040, 0.080)]
    line = (f"{path}: arrival {t[ia]:.4f} s, first max {p[im]:.0f} Pa at {t[im]:.4f} s, rise "
            f"{1e3 * (t[im] - t[ia]):.1f} ms, impulse over 10/20/40/80 ms "
            + " / ".join(f"{x:.0f}" for x in imp) + " Pa s")
    h = header_h(path)
    if u and h:
        i20 = next(i for i, x in enumerate(t) if x >= t[ia] - 0.020)
        umax = max(u[i20:im + 1])
        decel = 0.0
        lo = next(i for i, x in enumerate(t) if x >= t[ia] - 0.005)
        hi = next((i for i, x in enumerate(t) if x >= t[im] + 0.005), len(t) - 1)
        for k in range(lo, hi):
            j = k
            while j < len(t) - 1 and t[j] < t[k] + 0.004:
                j += 1
            if t[j] > t[k]:
                decel = max(decel, -(u[j] - u[k]) / (t[j] - t[k]))
        line += (f"; h {h:.4f} m, U1 max {umax:.2f} m/s, U1 at the first max {u[im]:.2f} m/s, "
                 f"rise / (h/U1) {(t[im] - t[ia]) / (h / umax):.2f}, decel {decel:.0f} m/s2, "
                 f"L {p[im] / (1000.0 * decel) if decel > 0 else float('nan'):.3f} m")
    c = h2_front(path)
    line += ("; H2 at 0.02/0.04/0.06/0.08 m " + " / ".join(f"{x:.4f}" for x in c)
             + f" s, 0.02 -> 0.08 m in {1e3 * (c[3] - c[0]):.1f} ms")
    return line


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) > 1 else 2)
    for path in sys.argv[1:]:
        print(stop(path))
