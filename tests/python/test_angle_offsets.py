# anisofit.fit(..., free=["dtheta-i"]) on samples whose recorded theta_i reads 0.5 deg above
# the truth: the default fit warns angle_offset with the offset it estimates, and the fit with
# the offset freed gives it back in to_json()["angle_offsets_deg"] within its error, without the
# warning; lambert refuses a view offset with a ValueError that says why.
import json

import numpy as np
import pytest

import anisofit

# The stability map's clean reference (T, a/c 0.05, b/c 0.25, ks 0.5, kd 0.1).
TRUTH = {"a": 0.05, "b": 0.25, "c": 1.0, "ks": 0.5, "kd": 0.1}


def offset_samples(seed=1, offset_deg=0.5):
    """2000 random samples (1 % noise) whose theta_i is recorded offset_deg too high; the
    samples that takes to 89.9 deg or beyond are left out."""
    d = anisofit.synth("takagi", TRUTH, "random", count=2000, noise_rel=0.01, seed=seed)
    theta_i = np.array(d.theta_i) + offset_deg
    keep = theta_i < 89.9
    return anisofit.Dataset(theta_i[keep], np.array(d.phi_i)[keep], np.array(d.theta_o)[keep],
                            np.array(d.phi_o)[keep], np.array(d.brdf)[keep],
                            source="theta_i read 0.5 deg high")


def test_the_offset_is_found_and_freed():
    # Property: held, the fit warns angle_offset naming --free dtheta-i with an estimate near
    # 0.5 deg; freed, the JSON gives dtheta_i within 3 of its errors of 0.5, and no warning.
    data = offset_samples()
    held = anisofit.fit(data, "takagi")
    warned = [w for w in held.warnings if w.code == "angle_offset"]
    assert warned, [w.code for w in held.warnings]
    assert "--free dtheta-i" in warned[0].message
    freed = anisofit.fit(data, "takagi", free=["dtheta-i"])
    assert "angle_offset" not in [w.code for w in freed.warnings]
    offsets = json.loads(freed.to_json())["angle_offsets_deg"]
    assert offsets["free"] == ["dtheta-i"]
    value, error = offsets["values"]["dtheta_i"], offsets["stderr"]["dtheta_i"]
    assert error > 0.0
    assert abs(value - 0.5) < 3.0 * error, offsets


def test_lambert_refuses_a_view_offset():
    # Property: lambert's intensity does not depend on the view, so an offset of the view's
    # angles cannot be fitted: a ValueError that says so.
    data = offset_samples()
    with pytest.raises(ValueError, match="lambert"):
        anisofit.fit(data, "lambert", free=["dtheta-o"])
