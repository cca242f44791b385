# Pickling: pickle.loads(pickle.dumps(x)) of every class a user holds (Dataset, FitResult,
# FitWarning, Candidate, Comparison) equals x in every attribute the user can read, and gives
# the same outputs (to_json, summary, eval), in this process and in another one.
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest

import anisofit

TRUTH = {"a": 0.1, "b": 0.3, "c": 1.0, "ks": (0.8, 0.6, 0.4), "kd": (0.1, 0.05, 0.02), "psi": 20.0}


def public_attributes(obj):
    return [n for n in dir(type(obj)) if not n.startswith("_") and not callable(getattr(obj, n))]


def same(a, b, where):
    """Equal as the user reads them: NaN equals NaN, arrays by value and dtype, objects of the
    package attribute by attribute."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape, where
        assert np.array_equal(a, b, equal_nan=True), where
        return
    if type(a).__module__.startswith("anisofit"):
        assert type(a) is type(b), where
        for name in public_attributes(a):
            same(getattr(a, name), getattr(b, name), f"{where}.{name}")
        return
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), where
        for k in a:
            same(a[k], b[k], f"{where}[{k!r}]")
        return
    if isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
        return
    assert type(a) is type(b) and a == b, (where, a, b)


@pytest.fixture(scope="module")
def data():
    return anisofit.synth("takagi", TRUTH, "random", count=600, grazing=40, noise_rel=0.02,
                          write_sigma=True, seed=2)


@pytest.fixture(scope="module")
def result(data):
    return anisofit.fit(data, "takagi", free=("psi", "ka"))


def test_a_fit_result_round_trips_in_every_field(result):
    # Property: every readable attribute of the copy equals the original's (the covariance,
    # the warnings and their values included), and so do to_json(), summary() and eval().
    copy = pickle.loads(pickle.dumps(result))
    fields = public_attributes(result)
    assert {"params", "stderr", "covariance", "warnings", "at_bound", "rmse_by_region"} <= set(fields)
    same(result, copy, "result")
    assert copy.to_json() == result.to_json()
    assert copy.summary() == result.summary()
    theta = np.linspace(0.0, 85.0, 50)
    for x, y in zip(result.eval(40.0, 10.0, theta, 200.0, jacobian=True),
                    copy.eval(40.0, 10.0, theta, 200.0, jacobian=True)):
        assert np.array_equal(x, y)


def test_a_result_with_warnings_round_trips_them(data):
    # Property: warnings keep their code, sentence and values (numbers, words and lists of
    # names alike), each warning pickled alone too.
    few = anisofit.fit(data.subset(list(range(12))), "takagi")
    assert few.warnings, "a fit to 12 samples warns"
    copy = pickle.loads(pickle.dumps(few))
    same(few.warnings, copy.warnings, "warnings")
    assert copy.to_json() == few.to_json()
    for w in few.warnings:
        same(w, pickle.loads(pickle.dumps(w)), w.code)


def test_a_dataset_round_trips_and_fits_the_same(data, result):
    # Property: the copy of a Dataset has the same arrays (RGB brdf, sigma), source and
    # warnings, and a fit of the copy is the fit of the original, bit for bit.
    copy = pickle.loads(pickle.dumps(data))
    same(data, copy, "data")
    assert len(copy) == len(data) and copy.sigma is not None
    refit = anisofit.fit(copy, "takagi", free=("psi", "ka"))
    assert refit.params == result.params
    loaded = anisofit.Dataset([10.0, 20.0], [0.0, 90.0], [30.0, 40.0], [180.0, 0.0], [0.5, 0.25])
    same(loaded, pickle.loads(pickle.dumps(loaded)), "one-channel dataset")


def test_a_comparison_and_its_candidates_round_trip(data):
    # Property: a Comparison's copy has the same selection, reason, table and candidates, each
    # candidate's fit equal to the original's in every field.
    selection = anisofit.compare(data, folds=2, models=["lambert", "takagi"], psi_free=False)
    copy = pickle.loads(pickle.dumps(selection))
    same(selection, copy, "comparison")
    assert [c.fit.to_json() for c in copy.candidates] == [c.fit.to_json() for c in selection.candidates]
    candidate = selection.candidates[selection.selected]
    same(candidate, pickle.loads(pickle.dumps(candidate)), "candidate")


def test_a_pickle_loads_in_another_process(result):
    # Property: the state holds everything (no pointer into this process): another
    # interpreter loads the pickle and writes the same JSON.
    code = "import pickle, sys, anisofit; sys.stdout.write(pickle.loads(sys.stdin.buffer.read()).to_json())"
    done = subprocess.run([sys.executable, "-c", code], input=pickle.dumps(result),
                          capture_output=True, check=True)
    assert done.stdout.decode() == result.to_json()


def test_a_state_of_another_kind_is_refused(result):
    # Property: unpickling a state that is not the object's raises ValueError, not a crash.
    state = result.__getstate__()
    blank = anisofit.FitResult.__new__(anisofit.FitResult)
    with pytest.raises((ValueError, TypeError)):
        blank.__setstate__((99, state[1]))
    with pytest.raises((ValueError, TypeError)):
        anisofit.Dataset.__new__(anisofit.Dataset).__setstate__(state)
