"""The textbook fit of model T in numpy + scipy, for the speed benchmark (scripts/bench.sh).

Reads a sample file written by `fit_bench --write-data` (theta_i, phi_i, theta_o, phi_o in
degrees and the BRDF), fits a, b, ks, kd with c = 1 and psi = 0 held by
scipy.optimize.least_squares (trust region reflective, bounds a, b in [1e-4, 1], ks, kd >= 0)
from the benchmark's shared start (a = b = 0.2, ks and kd solved linearly), once with the
default two-point Jacobian and once with the analytic one, and prints a JSON list of results
for `fit_bench --external`. Only least_squares is timed, not reading the file.

    python3 bench/scipy_fit.py SAMPLES.csv [--repeats 3] > scipy.json

The whole program as a numpy + scipy user writes it, for bench/whole_command.cc: reads the
file with pandas' C parser, fits once with the analytic Jacobian (as above) and writes a, b,
c (held at 1), ks, kd, the final cost, the evaluations, whether it converged and the seconds
spent reading and fitting as JSON to OUT.json (written beside it and renamed over it).

    python3 bench/scipy_fit.py --whole SAMPLES.csv OUT.json
"""
import json
import os
import sys
import time

import numpy as np
import pandas as pd
from scipy.optimize import least_squares


def load(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    data = np.loadtxt(lines[1:], delimiter=",", usecols=(0, 1, 2, 3, 4))  # after the header
    return geometry(*(data[:, k] for k in range(5)))


def geometry(ti, pi, to, po, f):
    """Half vectors, cos theta_i and intensities of the samples lit from above the horizon
    (angles in degrees), and the number of samples."""
    ti, pi, to, po = (np.radians(a) for a in (ti, pi, to, po))
    light = np.stack([np.sin(ti) * np.cos(pi), np.sin(ti) * np.sin(pi), np.cos(ti)])
    view = np.stack([np.sin(to) * np.cos(po), np.sin(to) * np.sin(po), np.cos(to)])
    h = light + view
    h /= np.linalg.norm(h, axis=0)
    keep = light[2] > 1e-12
    return h[:, keep], light[2, keep], (f * light[2])[keep], len(f)


def lobe_and_gradient(h, a, b):
    q1, q2, q3 = h[0] / a, h[1] / b, h[2]
    d = q1 * q1 + q2 * q2 + q3 * q3
    up = q3 > 0
    lobe = np.where(up, 2 * q3 / d, 0.0)
    k = np.where(up, 4 * q3 / (d * d), 0.0)
    return lobe, k * q1 * q1 / a, k * q2 * q2 / b


class Problem:
    """The least-squares problem of model T on the samples: residuals, the analytic Jacobian,
    the benchmark's shared start (a = b = 0.2, ks and kd solved linearly) and the bounds."""

    bounds = ([1e-4, 1e-4, 0.0, 0.0], [1.0, 1.0, np.inf, np.inf])

    def __init__(self, h, cos_i, target):
        self.h, self.cos_i, self.target = h, cos_i, target
        lobe0, _, _ = lobe_and_gradient(h, 0.2, 0.2)
        ks, kd = np.linalg.lstsq(np.stack([lobe0, cos_i], axis=1), target, rcond=None)[0]
        self.x0 = np.array([0.2, 0.2, max(ks, 0.0), max(kd, 0.0)])

    def residuals(self, x):
        lobe, _, _ = lobe_and_gradient(self.h, x[0], x[1])
        return x[3] * self.cos_i + x[2] * lobe - self.target

    def jacobian(self, x):
        lobe, da, db = lobe_and_gradient(self.h, x[0], x[1])
        return np.stack([x[2] * da, x[2] * db, lobe, self.cos_i], axis=1)


def whole(path, out_path):
    t0 = time.perf_counter()
    frame = pd.read_csv(path, engine="c", comment="#")
    h, cos_i, target, _ = geometry(*(frame[c].to_numpy() for c in
                                     ("theta_i", "phi_i", "theta_o", "phi_o", "brdf")))
    t1 = time.perf_counter()
    p = Problem(h, cos_i, target)
    result = least_squares(p.residuals, p.x0, jac=p.jacobian, bounds=p.bounds, method="trf")
    t2 = time.perf_counter()
    doc = {"program": "scipy_fit.py --whole", "data": path, "samples": int(len(target)),
           "a": float(result.x[0]), "b": float(result.x[1]), "c": 1.0,
           "ks": float(result.x[2]), "kd": float(result.x[3]), "cost": float(result.cost),
           "evaluations": int(result.nfev), "converged": bool(result.status > 0),
           "read_seconds": t1 - t0, "fit_seconds": t2 - t1}
    tmp = out_path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, out_path)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--whole":
        if len(sys.argv) != 4:
            print("usage: scipy_fit.py --whole SAMPLES.csv OUT.json", file=sys.stderr)
            sys.exit(2)
        whole(sys.argv[2], sys.argv[3])
        return
    path = sys.argv[1]
    repeats = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 3
    h, cos_i, target, samples = load(path)
    p = Problem(h, cos_i, target)
    residuals, jacobian, x0, bounds = p.residuals, p.jacobian, p.x0, p.bounds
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
