#!/usr/bin/env python3
"""What a user would write instead of `nomoto fit`: scipy.optimize.least_squares
over an RK4 simulation of the first-order Nomoto model T r' + r = K delta,
driven by the recorded rudder (linear between samples), heading and yaw rate
weighted by their noise, each file's initial heading offset and yaw rate
estimated. For bench/fit_vs_scipy.sh only (scipy is not a dependency of nomoto).

    scipy_fit.py FILE.csv...
"""
import csv
import math
import sys
import time

import numpy as np
from scipy.optimize import least_squares


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    col = lambda k: np.array([float(r[k]) for r in rows])
    return col("t_s"), np.radians(col("rudder_deg")), np.radians(col("heading_deg")), np.radians(col("yaw_rate_degps"))


def simulate(K, T, psi0, r0, t, d):
    psi = np.empty_like(t)
    r = np.empty_like(t)
    y = np.array([psi0, r0])
    f = lambda dd, y: np.array([y[1], (K * dd - y[1]) / T])
    for i in range(len(t)):
        psi[i], r[i] = y
        if i + 1 == len(t):
            break
        h = t[i + 1] - t[i]
        dm = 0.5 * (d[i] + d[i + 1])
        k1 = f(d[i], y)
        k2 = f(dm, y + 0.5 * h * k1)
        k3 = f(dm, y + 0.5 * h * k2)
        k4 = f(d[i + 1], y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return psi, r


def main(paths):
    files = [read(p) for p in paths]
    sig_psi, sig_r = math.radians(0.05), math.radians(0.02)

    def residuals(x):
        K, T = x[0], x[1]
        out = []
        for i, (t, d, psi, r) in enumerate(files):
            p, q = simulate(K, T, psi[0] + x[2 + 2 * i], x[3 + 2 * i], t, d)
            out.append((p - psi) / sig_psi)
            out.append((q - r) / sig_r)
        return np.concatenate(out)

    x0 = [0.05, 30.0] + [0.0, 0.0] * len(files)
    start = time.perf_counter()
    res = least_squares(residuals, x0, x_scale="jac")
    wall = time.perf_counter() - start
    print(f"scipy least_squares + RK4: K = {res.x[0]:.6g} 1/s, T = {res.x[1]:.6g} s, "
          f"{res.nfev} function evaluations, {wall:.2f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
