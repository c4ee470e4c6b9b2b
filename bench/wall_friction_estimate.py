#!/usr/bin/env python3
"""wall_friction_estimate.py: an order of magnitude for the energy real water loses to wall
friction in the dam break by T = 3 (issue 22's energy goal), to set against the simulator's.

The flow is Ritter's shallow-water dam break (depth h0 = 2a released at t = 0 into a dry
channel: u = 2/3 (c0 + x/t), h = (2 c0 - x/t)^2 / (9 g) between x = -c0 t and 2 c0 t, c0 =
sqrt(g h0), x from the gate). The floor (width W) and the two side walls (wetted height h) carry
a wall shear stress tau(u, age), age the time since the flow reached the point (a point behind
the gate since t = 0), and the power lost is the integral of tau u over the wetted walls:
  laminar    impulsively started flow over a plate (Stokes' first problem): tau = rho u
             sqrt(nu / (pi age));
  turbulent  flat-plate skin friction with the 1/7 power law, cf = 0.0592 Re^-0.2, Re = u^2
             age / nu (the run length u age).
Ritter's tip runs at 2 c0 with h -> 0, faster than any experiment's, so both figures lean
high; they are an order of magnitude, not a prediction. Energies are fractions of M g a (the
column's potential energy above the floor, as blobcast-bench-validate --only study gives them).

usage: wall_friction_estimate.py [--a A] [--width W] [--nu NU]
  --a A      the column's width a in m (default 0.25, the dambreak scene; Martin & Moyce's
             was 2.25 in = 0.05715 m); the column is 2a high
  --width W  the channel's width in m (default a)
  --nu NU    kinematic viscosity in m^2/s (default 1e-6, water)
"""
import math
import sys


def ritter(x, t, c0, g, h0):
    if x <= -c0 * t:
        return h0, 0.0
    if x >= 2 * c0 * t:
        return 0.0, 0.0
    return (2 * c0 - x / t) ** 2 / (9 * g), 2.0 / 3.0 * (c0 + x / t)


def lost(model, a, W, nu, floor=1.0, sides=1.0, nt=400, nx=400):
    g, rho, h0 = 9.81, 1000.0, 2 * a
    c0, t_end = math.sqrt(g * h0), 3.0 / math.sqrt(2 * g / a)
    E = 0.0
    for it in range(nt):
        t = (it + 0.5) * t_end / nt
        x0, x1 = -a, 2 * c0 * t
        dx = (x1 - x0) / nx
        P = 0.0
        for ix in range(nx):
            x = x0 + (ix + 0.5) * dx
            h, u = ritter(x, t, c0, g, h0)
            if u <= 0.0:
                continue
            age = t - max(0.0, x / (2 * c0))
            if model == "laminar":
                tau = rho * u * math.sqrt(nu / (math.pi * age))
            else:
                re = max(u * u * age / nu, 1.0)
                tau = 0.5 * rho * u * u * 0.0592 * re ** -0.2
            P += tau * u * (W * floor + 2 * h * sides) * dx
        E += P * t_end / nt
    return E, rho * a * 2 * a * W * g * a, t_end


def main(argv):
    a, W, nu = 0.25, None, 1e-6
    i = 1
    while i < len(argv):
        if argv[i] in ("-h", "--help"):
            print("usage:" + __doc__.split("usage:")[1], end="")
            return 0
        if i + 1 >= len(argv) or argv[i] not in ("--a", "--width", "--nu"):
            print("wall_friction_estimate.py: unknown or incomplete option %s (see --help)" % argv[i], file=sys.stderr)
            return 2
        try:
            v = float(argv[i + 1])
        except ValueError:
            v = -1.0
        if not v > 0.0:
            print("wall_friction_estimate.py: %s needs a positive number, not %s" % (argv[i], argv[i + 1]), file=sys.stderr)
            return 2
        if argv[i] == "--a":
            a = v
        elif argv[i] == "--width":
            W = v
        else:
            nu = v
        i += 2
    W = a if W is None else W
    for m in ("laminar", "turbulent"):
        E, mga, t_end = lost(m, a, W, nu)
        ef, _, _ = lost(m, a, W, nu, sides=0.0)
        print("a = %.5f m, width %.3f m, nu %g m^2/s, %-9s: lost by T = 3 (t = %.3f s) %.3g J = %.2f %% "
              "of M g a (%.3g J); the floor alone %.2f %%" % (a, W, nu, m, t_end, E, 100 * E / mga, mga, 100 * ef / mga))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
