"""The textbook fit of model T in numpy + scipy, for the speed benchmark (scripts/bench.sh).

Reads a sample file written by `fit_bench --write-data` (theta_i, phi_i, theta_o, phi_o in
degrees and the BRDF), fits a, b, ks, kd with c = 1 and psi = 0 held by
scipy.optimize.least_squares (trust region reflective, bounds a, b in [1e-4, 1], ks, kd >= 0)
from the benchmark's shared start (a = b = 0.2, ks and kd solved linearly), once with the
default two-point Jacobian and once with the analytic one, and prints a JSON list of results
for `fit_bench --external`. Only least_squares is timed, not reading the file.

    python3 bench/scipy_fit.py SAMPLES.csv [--repeats 3] > scipy.json
"""
import json
import sys
import time

import numpy as np
from scipy.optimize import least_squares


def load(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    data = np.loadtxt(lines[1:], delimiter=",", usecols=(0, 1, 2, 3, 4))  # after the header
    ti, pi, to, po, f = (np.radians(data[:, k]) if k < 4 else data[:, k] for k in range(5))
    light = np.stack([np.sin(ti) * np.cos(pi), np.sin(ti) * np.sin(pi), np.cos(ti)])
    view = np.stack([np.sin(to) * np.cos(po), np.sin(to) * np.sin(po), np.cos(to)])
    h = light + view
    h /= np.linalg.norm(h, axis=0)
    keep = light[2] > 1e-12
    return h[:, keep], light[2, keep], (f * light[2])[keep], len(data)


def lobe_and_gradient(h, a, b):
    q1, q2, q3 = h[0] / a, h[1] / b, h[2]
    d = q1 * q1 + q2 * q2 + q3 * q3
    up = q3 > 0
    lobe = np.where(up, 2 * q3 / d, 0.0)
    k = np.where(up, 4 * q3 / (d * d), 0.0)
    return lobe, k * q1 * q1 / a, k * q2 * q2 / b


def main():
    path = sys.argv[1]
    repeats = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 3
    h, cos_i, target, samples = load(path)

    def residuals(x):
        lobe, _, _ = lobe_and_gradient(h, x[0], x[1])
        return x[3] * cos_i + x[2] * lobe - target

    def jacobian(x):
        lobe, da, db = lobe_and_gradient(h, x[0], x[1])
        return np.stack([x[2] * da, x[2] * db, lobe, cos_i], axis=1)

    lobe0, _, _ = lobe_and_gradient(h, 0.2, 0.2)
    ks, kd = np.linalg.lstsq(np.stack([lobe0, cos_i], axis=1), target, rcond=None)[0]
    x0 = np.array([0.2, 0.2, max(ks, 0.0), max(kd, 0.0)])
    bounds = ([1e-4, 1e-4, 0.0, 0.0], [1.0, 1.0, np.inf, np.inf])
    out = []
    for name, jac in (("scipy least_squares (trf, 2-point Jacobian)", "2-point"),
                      ("scipy least_squares (trf, analytic Jacobian)", jacobian)):
        walls, cpus, result = [], [], None
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            result = least_squares(residuals, x0, jac=jac, bounds=bounds, method="trf")
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        out.append({"method": name, "samples": samples, "threads": 1, "wall_ms": 1e3 * float(np.median(walls)),
                    "cpu_ms": 1e3 * float(np.median(cpus)),
                    "a": float(result.x[0]), "b": float(result.x[1]), "ks": float(result.x[2]),
                    "converged": bool(result.status > 0), "iterations": int(result.nfev)})
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
