# anisofit.fit and anisofit.compare on data that holds no signal (all zero, all negative, dark
# noise around zero), on data a lambert fits exactly (constant) and on a single sample: every
# call returns or raises ValueError with a sentence, never takes the interpreter down, and
# gives no infinity, and NaN only where the module documents it (a standard error that is not
# determined). A model that is zero everywhere says so, with no standard error.
import json
import math
import re

import numpy as np
import pytest

import anisofit

MODELS = ["lambert", "takagi-iso", "takagi", "ohira"]
NON_FINITE = re.compile(r"(^|[^A-Za-z_])[-+]?(nan|inf|infinity)([^A-Za-z_]|$)", re.IGNORECASE)


@pytest.fixture(scope="module")
def geometry():
    # The geometries of a synth design: model T, 200 random samples.
    made = anisofit.synth("takagi", {"a": 0.05, "b": 0.2, "ks": 0.5, "kd": 0.1}, "random",
                          count=200, seed=1)
    return [np.array(a) for a in (made.theta_i, made.phi_i, made.theta_o, made.phi_o)]


def dataset(geometry, brdf, name, rows=None):
    angles = [a[:rows] for a in geometry]
    return anisofit.Dataset(*angles, np.asarray(brdf, dtype=float)[:rows], source=name)


@pytest.fixture(scope="module")
def datasets(geometry):
    n = len(geometry[0])
    rng = np.random.default_rng(7)
    return {
        "zero": dataset(geometry, np.zeros(n), "zero"),
        "negative": dataset(geometry, np.full(n, -1.5), "negative"),
        "constant": dataset(geometry, np.full(n, 0.7), "constant"),
        "dark": dataset(geometry, rng.normal(0.0, 1e-3, n), "dark"),
    }


def assert_finite_text(text, what):
    # The base64 of embedded images (data: URIs) spells anything: not text a reader sees.
    text = re.sub(r"data:[^\"')]*", "data:", text)
    match = NON_FINITE.search(text)
    assert match is None, f"{what}: {text[max(0, match.start() - 60):match.end() + 20]}"


def values_of(mapping):
    for v in mapping.values():
        yield from (v if isinstance(v, tuple) else (v,))


def check_fit(result, what):
    # Parameters, errors by region and criteria are numbers; a standard error is a number or
    # NaN (not determined), never infinite; the JSON and every message hold no NaN or infinity.
    for v in values_of(result.params):
        assert math.isfinite(v), what
    for v in values_of(result.stderr):
        assert math.isfinite(v) or math.isnan(v), what
    for v in (result.rmse, result.aic, result.bic):
        assert math.isfinite(v), what
    for v in result.rmse_by_region.values():
        assert v is None or math.isfinite(v), what
    assert not np.isinf(result.covariance).any(), what
    text = result.to_json()
    assert_finite_text(text, what)
    json.loads(text)
    for w in result.warnings:
        assert_finite_text(w.message, what)
        for v in w.values.values():
            assert not (isinstance(v, float) and not math.isfinite(v)), (what, w.code)


@pytest.mark.parametrize("name", ["zero", "negative", "constant", "dark"])
@pytest.mark.parametrize("model", MODELS)
def test_every_member_fits_every_data(datasets, name, model):
    check_fit(anisofit.fit(datasets[name], model), f"{name} {model}")


@pytest.mark.parametrize("name", ["zero", "negative"])
@pytest.mark.parametrize("model", MODELS)
def test_a_zero_model_says_the_data_hold_no_signal(datasets, name, model):
    # The model is zero everywhere: kd (and ks) at 0, no standard error, and a warning in words.
    result = anisofit.fit(datasets[name], model)
    assert result.params["kd"] == 0.0
    for name_, se in result.stderr.items():
        assert math.isnan(se), f"{name} {model}: {name_} = {se}"
    codes = [w.code for w in result.warnings]
    assert "no_signal" in codes, codes
    assert "no signal" in next(w.message for w in result.warnings if w.code == "no_signal")


def test_one_sample_is_refused_with_a_sentence(geometry):
    one = dataset(geometry, [0.3], "one", rows=1)
    for model in MODELS:
        with pytest.raises(ValueError, match="usable residuals for"):
            anisofit.fit(one, model)
    with pytest.raises(ValueError, match="could be fitted"):
        anisofit.compare(one, folds=0)


@pytest.mark.parametrize("name", ["zero", "negative", "constant", "dark"])
def test_compare_ends_cleanly(datasets, tmp_path, name):
    out = tmp_path / name
    selection = anisofit.compare(datasets[name], out=out, folds=2, render_size=24,
                                 render_samples=1)
    assert_finite_text(selection.reason, name)
    for line in selection.summary:
        assert_finite_text(line, name)
    for row in selection.table:
        for key in ("rmse", "aic", "bic", "delta_bic", "heldout_rmse", "heldout_stderr"):
            assert math.isfinite(row[key]), (name, row["label"], key)
    for c in selection.candidates:
        check_fit(c.fit, f"{name} {c.label}")
    for path in out.iterdir():
        if path.suffix in (".json", ".html", ".svg"):
            assert_finite_text(path.read_text(), f"{name}: {path.name}")
    if name in ("zero", "negative"):
        assert selection.model is None, selection.model
        assert "no signal" in selection.reason, selection.reason
        assert json.loads((out / "report.json").read_text())["selected_model"] is None
