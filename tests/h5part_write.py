#!/usr/bin/env python3
"""h5part_write.py FILE MODE: writes an H5Part-style HDF5 file as SPH-EXA does (Step#N
groups, one rank-1 dataset per quantity: x y z vx vy vz rho p h m; a time attribute), with
Debian's python3-h5py, for test_ecosystem. MODE good, or a damage in Step#0: short (rho one
value short), nan (p[7] NaN), rank (rho of rank 3); or gap: the steps are Step#0, Step#7 and
Step#1000000000 (times 0, 0.25, 0.5), for an import that must not walk the numbers between;
or the kernel matrices "aniso" of node i (xx xy xz yy yz zz = 50 + i/4, 1, 0.5, 60, -2, 70)
in every step: aniso6 as [N][6], aniso33 as [N][3][3], aniso-asym with node 5's yx 3 (xy 1),
aniso-cond with node 8's zz 5000."""
import sys

import h5py
import numpy as np

path, mode = sys.argv[1], sys.argv[2]
n = 300
with h5py.File(path, "w") as f:
    for s in range(3):
        g = f.create_group("Step#%d" % ((0, 7, 1000000000)[s] if mode == "gap" else s))
        g.attrs["time"] = 0.25 * s
        i = np.arange(n)
        z = (i // 60) * 0.01 + 0.001 * s
        g["x"] = (i % 10) * 0.01
        g["y"] = ((i // 10) % 6) * 0.01
        g["z"] = z
        g["vx"] = np.full(n, 0.5)
        g["vy"] = 0.001 * i
        g["vz"] = np.full(n, -1.0 * s)
        g["rho"] = 1000.0 + i
        g["p"] = 9810.0 * (0.05 - z)
        g["h"] = np.full(n, 0.01)
        g["m"] = 1e-3 * (1.0 + (i % 4))
        if s == 0 and mode == "short":
            del g["rho"]
            g["rho"] = np.ones(n - 1)
        if s == 0 and mode == "nan":
            p = np.ones(n)
            p[7] = np.nan
            del g["p"]
            g["p"] = p
        if s == 0 and mode == "rank":
            del g["rho"]
            g["rho"] = np.ones((n, 2, 2))
        if mode.startswith("aniso"):
            m = np.zeros((n, 6))
            m[:, 0] = 50.0 + 0.25 * i
            m[:, 1], m[:, 2], m[:, 3], m[:, 4], m[:, 5] = 1.0, 0.5, 60.0, -2.0, 70.0
            if mode == "aniso-cond":
                m[8, 5] = 5000.0
            if mode in ("aniso6", "aniso-cond"):
                g["aniso"] = m.astype(np.float32)
            else:
                t = m[:, [0, 1, 2, 1, 3, 4, 2, 4, 5]].reshape(n, 3, 3)
                if mode == "aniso-asym":
                    t[5, 1, 0] = 3.0
                g["aniso"] = t
