# anisofit.fit(..., free=["light-scale"]) on samples of four fixed lights, one 5 % brighter:
# one scale per light in to_json()["light_scales"], the bright light held at 1, the others at
# 1 / 1.05 within their errors; refused, with a ValueError that says why, on samples without
# fixed lights.
import json

import numpy as np
import pytest

import anisofit

# A weak lobe (ks * 2c = 0.2 against kd = 0.5) turned by psi = 20 deg, as in
# tests/fit_light_scale_test.cc.
TRUTH = {"a": 0.1, "b": 0.4, "c": 1.0, "ks": 0.1, "kd": 0.5, "psi": 20.0}


def lights(factor, seed=2):
    """400 samples under lights at theta_i 30, 50 and phi_i 0, 90 (1 % noise), the values of
    the light at (30, 0) multiplied by `factor` (synth makes equal lights)."""
    d = anisofit.synth("takagi", TRUTH, "lights", light_theta=[30, 50], plane_phi_i=[0, 90],
                       count=400, noise_rel=0.01, seed=seed)
    theta_i, phi_i = np.array(d.theta_i), np.array(d.phi_i)
    brdf = np.array(d.brdf)
    bright = (theta_i == 30.0) & (phi_i == 0.0)
    assert bright.sum() == 100
    brdf[bright] *= factor
    return anisofit.Dataset(theta_i, phi_i, np.array(d.theta_o), np.array(d.phi_o), brdf,
                            source="four lights, one bright")


def test_the_scales_are_in_the_json():
    # Property: with "light-scale" freed the JSON lists the four lights, the bright one held at
    # 1 and the other three within 3 errors of 1 / 1.05; the scales count in n_free, and the
    # fit without them warns light_scale_differs while this one does not.
    data = lights(1.05)
    held = anisofit.fit(data, "takagi", free=["psi"])
    assert "light_scale_differs" in [w.code for w in held.warnings]
    freed = anisofit.fit(data, "takagi", free=["psi", "light-scale"])
    assert "light_scale_differs" not in [w.code for w in freed.warnings]
    j = json.loads(freed.to_json())
    scales = j["light_scales"]
    assert len(scales) == 4
    bright = [s for s in scales if s["theta_i_deg"] == 30.0 and s["phi_i_deg"] == 0.0]
    assert len(bright) == 1 and bright[0]["held"] and bright[0]["scale"] == 1.0
    for s in scales:
        assert s["samples"] == 100
        if s["held"]:
            continue
        assert s["error"] > 0.0
        assert abs(s["scale"] - 1.0 / 1.05) < 3.0 * s["error"], s
    assert j["light_scale_rounds"] >= 2
    assert freed.n_free == held.n_free + 3


def test_a_random_design_is_refused():
    # Property: samples without fixed lights (the random design: one light a sample) are
    # refused with a ValueError that says why and what to do.
    data = anisofit.synth("takagi", TRUTH, "random", count=400, noise_rel=0.01, seed=1)
    with pytest.raises(ValueError, match="do not fall under a few fixed lights.*leave --free light-scale out"):
        anisofit.fit(data, "takagi", free=["psi", "light-scale"])


def test_compare_report_with_the_scales_is_valid(tmp_path):
    # Property: `compare --free light-scale` on the same samples writes a report.json valid
    # against docs/schemas/compare-report.schema.json, with the four lights' scales, the bright
    # one held at 1, and options.free_light_scale true.
    from conftest import run_cli
    from test_json_schemas import errors

    samples = tmp_path / "lights.csv"
    lights(1.05).to_csv(samples)
    out = tmp_path / "report.json"
    run_cli("compare", samples, "--out", tmp_path / "rep", "--folds", "0", "--threads", "2",
            "--free", "light-scale", "--json-out", out)
    doc = json.loads(out.read_text())
    assert errors("compare-report", doc) == []
    assert doc["options"]["free_light_scale"] is True
    lights_json = doc["light_scales"]["lights"]
    assert len(lights_json) == 4
    assert [l["held"] for l in lights_json].count(True) == 1
    held = next(l for l in lights_json if l["held"])
    assert (held["theta_i_deg"], held["phi_i_deg"], held["scale"]) == (30.0, 0.0, 1.0)
