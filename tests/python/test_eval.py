# anisofit.eval: the command line's values bit for bit, the analytic Jacobian against central
# differences, and numpy broadcasting of the angles.
import csv
import itertools
import math

import numpy as np
import pytest

import anisofit
from conftest import cli_json, run_cli

TAKAGI = {"a": 0.12, "b": 0.35, "c": 1.3, "ks": 0.8, "kd": 0.15, "ka": 0.01, "psi": 25.0}
OHIRA = {"p": 0.3, "q": 0.12, "r": 0.9, "ks": 1.1, "kd": 0.05, "psi": -40.0}
RGB = {"a": 0.2, "b": 0.4, "ks": (0.9, 0.6, 0.3), "kd": (0.1, 0.2, 0.3), "psi": 10.0}


def cli_params(params):
    out = []
    for name, value in params.items():
        text = ",".join(repr(float(v)) for v in value) if isinstance(value, tuple) else repr(float(value))
        out += ["--param", f"{name}={text}"]
    return out


GRID = list(
    itertools.product(
        [0.0, 15.0, 30.0, 52.5, 70.0, 85.0, 89.9, 90.0],
        [0.0, 37.5, 90.0, 200.0],
        [0.0, 10.0, 30.0, 60.0, 75.0, 88.0],
        [0.0, 90.0, 180.0, 217.5, 333.0],
    )
)


@pytest.mark.parametrize(
    "model,params", [("takagi", TAKAGI), ("ohira", OHIRA), ("takagi", RGB)], ids=["takagi", "ohira", "rgb"]
)
def test_eval_equals_the_command_line_bit_for_bit_on_a_grid(tmp_path, model, params):
    # Property: for every geometry of a grid (including theta_i = 90, where the BRDF is
    # undefined) eval returns exactly the doubles `anisofit eval --samples` writes.
    grid = np.array(GRID)
    samples = tmp_path / "grid.csv"
    with open(samples, "w") as f:
        f.write("theta_i,phi_i,theta_o,phi_o\n")
        for row in GRID:
            f.write(",".join(repr(v) for v in row) + "\n")
    out = tmp_path / "out.csv"
    run_cli("eval", "--model", model, *cli_params(params), "--samples", samples, "--out", out)
    with open(out) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    brdf, intensity = anisofit.eval(model, params, grid[:, 0], grid[:, 1], grid[:, 2], grid[:, 3])
    rgb = brdf.ndim == 2
    suffixes = ["_r", "_g", "_b"] if rgb else [""]
    assert len(rows) == len(GRID)
    for i, row in enumerate(rows):
        for ch, s in enumerate(suffixes):
            got_i = intensity[i, ch] if rgb else intensity[i]
            got_f = brdf[i, ch] if rgb else brdf[i]
            assert got_i == float(row["intensity" + s]), (i, GRID[i])
            if row["brdf_model" + s] == "":
                assert GRID[i][0] == 90.0 and math.isnan(got_f)
            else:
                assert got_f == float(row["brdf_model" + s]), (i, GRID[i])


def test_eval_equals_eval_json_at_single_points():
    # Property: the one-geometry command (--json) gives the same intensity and BRDF bits.
    for geometry in [(30, 0, 30, 180), (75, 45, 80, 200), (10, 300, 60, 100)]:
        ti, pi, to, po = geometry
        j = cli_json(
            "eval", "--model", "takagi", *cli_params(TAKAGI), "--theta-i", ti, "--phi-i", pi,
            "--theta-o", to, "--phi-o", po, "--json",
        )
        brdf, intensity = anisofit.eval("takagi", TAKAGI, ti, pi, to, po)
        assert float(intensity) == j["intensity"] and float(brdf) == j["brdf"]


@pytest.mark.parametrize("model,params", [("takagi", TAKAGI), ("ohira", OHIRA), ("takagi", RGB)],
                         ids=["takagi", "ohira", "rgb"])
def test_jacobian_agrees_with_central_differences(model, params):
    # Property: every column of the analytic Jacobian (psi per degree) matches a central
    # difference of eval's intensity, at geometries away from the lobe's edge.
    rng = np.random.default_rng(7)
    n = 40
    ti, to = rng.uniform(5, 60, n), rng.uniform(5, 60, n)
    pi, po = rng.uniform(0, 360, n), rng.uniform(0, 360, n)
    # Mostly near the mirror direction, where the lobe is large and varies.
    po[: n // 2] = pi[: n // 2] + 180 + rng.uniform(-20, 20, n // 2)
    _, intensity, jac = anisofit.eval(model, params, ti, pi, to, po, jacobian=True)
    rgb = intensity.ndim == 2
    columns = anisofit.jacobian_columns(model, 3 if rgb else 1)
    assert jac.shape[-1] == len(columns)
    # Every parameter given explicitly; per-channel ones as three values for an RGB model.
    full = dict(anisofit.param_defaults(model), **params)
    if rgb:
        for k in ("ks", "kd", "ka"):
            full[k] = list(full[k]) if isinstance(full[k], (tuple, list)) else [full[k]] * 3
    for col, label in enumerate(columns):
        name, _, ch = label.partition("[")
        ch = int(ch[:-1]) if ch else None

        def shifted(delta):
            p = {k: (list(v) if isinstance(v, list) else v) for k, v in full.items()}
            if ch is None:
                p[name] += delta
            else:
                p[name][ch] += delta
            return anisofit.eval(model, p, ti, pi, to, po)[1]

        value = full[name] if ch is None else full[name][ch]
        h = 1e-6 * max(abs(value), 1.0)
        numeric = (shifted(h) - shifted(-h)) / (2 * h)
        analytic = jac[..., col]
        scale = np.max(np.abs(numeric)) + 1e-12
        assert np.max(np.abs(analytic - numeric)) <= 1e-5 * scale + 1e-9, label


def test_angles_broadcast_like_numpy_and_rgb_adds_an_axis():
    # Property: the result has numpy's broadcast shape of the four angles, a last axis of 3
    # for an RGB model, and the Jacobian one more axis of the parameter count.
    ti = np.array([[10.0], [20.0], [30.0]])
    po = np.array([0.0, 90.0, 180.0, 270.0])
    brdf, intensity = anisofit.eval("takagi", TAKAGI, ti, 0.0, 40.0, po)
    assert brdf.shape == intensity.shape == (3, 4)
    assert intensity[1, 2] == anisofit.eval("takagi", TAKAGI, 20.0, 0.0, 40.0, 180.0)[1]
    brdf, intensity, jac = anisofit.eval("takagi", RGB, ti, 0.0, 40.0, po, jacobian=True)
    assert intensity.shape == (3, 4, 3) and jac.shape == (3, 4, 3, 13)
    scalar = anisofit.eval("ohira", OHIRA, 30, 0, 30, 180)[1]
    assert scalar.shape == ()


def test_radians_give_the_values_of_degrees():
    # Property: degrees=False takes radians and gives the values of the same angles in degrees.
    deg = anisofit.eval("takagi", TAKAGI, 35.0, 20.0, 50.0, 190.0)[1]
    rad = anisofit.eval("takagi", TAKAGI, *np.radians([35.0, 20.0, 50.0, 190.0]), degrees=False)[1]
    assert rad == pytest.approx(deg, rel=1e-13)
