# anisofit.fit: the same JSON as the command line for the same samples, recovery of known
# parameters from synthetic data, the covariance, and the GIL released during a fit.
import _thread
import json
import threading
import time

import numpy as np
import pytest

import anisofit
from conftest import run_cli

TRUTH = {"a": 0.1, "b": 0.3, "c": 1.0, "ks": 0.8, "kd": 0.1, "psi": 20.0}


@pytest.fixture(scope="module")
def synthetic():
    return anisofit.synth("takagi", TRUTH, "random", count=3000, grazing=100, noise_rel=0.01, seed=5)


def without_timing(j):
    return {k: v for k, v in j.items() if k not in ("seconds", "load_seconds", "stage_seconds")}


def test_fit_from_numpy_arrays_writes_the_json_of_the_command_line(tmp_path, synthetic):
    # Property: samples given as numpy arrays and fitted in Python give the JSON that
    # `anisofit fit --json` writes for the same samples in a CSV file, every key and value
    # except the wall times.
    path = tmp_path / "samples.csv"
    synthetic.to_csv(path)
    arrays = [np.array(a) for a in (synthetic.theta_i, synthetic.phi_i, synthetic.theta_o, synthetic.phi_o)]
    data = anisofit.Dataset(*arrays, np.array(synthetic.brdf), source=str(path))
    result = anisofit.fit(data, "takagi", free=("psi",))
    out = tmp_path / "fit.json"
    run_cli("fit", path, "--model", "takagi", "--free", "psi", "--json-out", out)
    cli = json.loads(out.read_text())
    mine = json.loads(result.to_json())
    assert without_timing(mine) == without_timing(cli)
    assert mine.keys() == cli.keys()
    # And a file loaded by anisofit.load gives the same result.
    loaded = anisofit.fit(anisofit.load(path), "takagi", free="psi")
    assert without_timing(json.loads(loaded.to_json())) == without_timing(cli)


def test_synth_then_fit_recovers_the_true_parameters(synthetic):
    # Property: the gauge-invariant quantities and psi of a takagi fit to 1% noise land within
    # four standard errors of the truth, and those errors are small.
    result = anisofit.fit(synthetic, "takagi")  # psi free by default for takagi
    assert "psi" in result.free
    truth = {"a/c": 0.1, "b/c": 0.3, "ks*c": 0.8}
    for name, value in truth.items():
        est, se = result.invariants[name], result.invariants_stderr[name]
        assert abs(est - value) < 4 * se, name
        assert se < 0.02 * value, name
    assert abs(result.params["psi"] - 20.0) < 4 * result.stderr["psi"]
    assert abs(result.params["kd"] - 0.1) < 4 * result.stderr["kd"]
    assert result.converged


def test_covariance_matches_the_standard_errors(synthetic):
    # Property: the covariance's diagonal is the square of the reported standard errors, it is
    # symmetric, and its rows follow .free.
    result = anisofit.fit(synthetic, "takagi", free=("psi", "ka"))
    cov = result.covariance
    assert cov.shape == (len(result.free), len(result.free))
    np.testing.assert_allclose(cov, cov.T, rtol=1e-12)
    for i, name in enumerate(result.free):
        assert cov[i, i] == pytest.approx(result.stderr[name] ** 2, rel=1e-12)
    assert set(result.rmse_by_region) == {"grazing_same_side", "specular", "retro", "other"}
    assert result.n_by_region["grazing_same_side"] >= 100


def test_a_fit_releases_the_gil_and_ctrl_c_stops_it(synthetic):
    # Properties: (1) while a fit runs in one thread, another Python thread keeps running
    # (with the GIL held throughout, the ticker could not run between the fit's start and
    # end); (2) Ctrl-C (SIGINT, as interrupt_main simulates it) during the same fit raises
    # KeyboardInterrupt well before the fit would have ended.
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    t = threading.Thread(target=ticker)
    t.start()
    time.sleep(0.05)
    # The fit must last long enough to tell (at least 0.5 s): the samples are doubled until it
    # does, so the test holds on a fast idle machine as on a loaded one. Log residuals, whose
    # passes are the general loop's (several times slower than the vector pass of linear
    # ones), keep the data small.
    count = 600000
    while True:
        big = anisofit.synth("takagi", TRUTH, "random", count=count, noise_rel=0.01, seed=2)
        start = time.perf_counter()
        result = anisofit.fit(big, "takagi", residual="log", threads=1)
        end = time.perf_counter()
        full = end - start
        if full > 0.5 or count >= 8 * 600000:
            break
        count *= 2
    done.set()
    t.join()
    assert full > 0.5, "the fit is too short to tell"
    inside = [x for x in ticks if start + 0.1 * full < x < end - 0.1 * full]
    assert len(inside) >= 10, (len(inside), full)
    assert result.converged

    timer = threading.Timer(0.25 * full, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        anisofit.fit(big, "takagi", residual="log", threads=1)
    stopped = time.perf_counter() - start
    timer.join()
    assert stopped < 0.7 * full, (stopped, full)


def test_load_reads_the_measurement_formats_of_the_command_line(tmp_path):
    # Property: anisofit.load goes through the command line's reader dispatch: a UTIA table
    # written by `anisofit tabulate` loads by its extension with the same samples and the same
    # fit domain options (max_theta, subsample) as `anisofit fit` would use, and fits back to
    # the model it was made from.
    table = tmp_path / "t.bin"
    run_cli("tabulate", "--model", "takagi", "--param", "a=0.2", "--param", "b=0.5",
            "--param", "c=1", "--param", "ks=0.3", "--param", "kd=0.1", "--utia", table)
    everything = anisofit.load(table)
    assert everything.channels == 3
    low = anisofit.load(table, max_theta=45)
    assert 0 < len(low) < len(everything)
    assert max(low.theta_i) <= 45 and max(low.theta_o) <= 45
    every_third = anisofit.load(table, format="utia", subsample=3)
    assert len(every_third) == (len(everything) + 2) // 3
    result = anisofit.fit(everything, "takagi", free=())
    a_over_c, b_over_c = result.invariants["a/c"], result.invariants["b/c"]
    assert abs(a_over_c - 0.2) < 1e-6 and abs(b_over_c - 0.5) < 1e-6
    with pytest.raises(ValueError, match="unknown option"):
        anisofit.load(table, colour="red")


def saturated_dataset():
    # Model T (a/c 0.1, b/c 0.4, ks 0.8, kd 0.1), 3000 random samples, 1 % noise, clipped at
    # 30 % of the lobe's peak (kd + 2 ks c) and quantised to 8 bits of that ceiling.
    clean = anisofit.synth(
        "takagi", {"a": 0.1, "b": 0.4, "c": 1.0, "ks": 0.8, "kd": 0.1}, "random", count=3000, noise_rel=0.01, seed=4
    )
    step = 0.3 * 1.7 / 255
    brdf = np.round(np.minimum(np.array(clean.brdf), 0.3 * 1.7) / step) * step
    arrays = [np.array(a) for a in (clean.theta_i, clean.phi_i, clean.theta_o, clean.phi_o)]
    return anisofit.Dataset(*arrays, brdf, source="saturated"), 255 * step, int(np.sum(brdf == 255 * step))


def test_ceiling_by_name_as_the_command_line_takes_it():
    # Property: fit() takes ceiling= as --ceiling does: by default the pile-up is found and
    # named (count and ceiling in the warning's values), the lobe then near the truth; "none"
    # fits every value as measured (no warning, a/c more than 50 % too wide); a number censors
    # the samples at it; anything that is not a positive number, "auto" or "none" raises
    # ValueError with the sentence.
    data, ceiling, at = saturated_dataset()
    auto = anisofit.fit(data, "takagi", free=())
    found = [w for w in auto.warnings if w.code == "saturated"]
    assert len(found) == 1
    assert found[0].values["count"] == at and found[0].values["ceiling"] == pytest.approx(ceiling)
    assert abs(auto.invariants["a/c"] - 0.1) < 4 * auto.invariants_stderr["a/c"]
    none = anisofit.fit(data, "takagi", free=(), ceiling="none")
    assert not [w for w in none.warnings if w.code == "saturated"]
    assert none.invariants["a/c"] > 1.5 * 0.1
    given = anisofit.fit(data, "takagi", free=(), ceiling=ceiling)
    assert [w.values["source"] for w in given.warnings if w.code == "saturated"] == ["given"]
    for bad in (-1.0, 0, float("nan"), float("inf"), "high", True):
        with pytest.raises(ValueError, match="ceiling: .* is not a ceiling: give the BRDF value"):
            anisofit.fit(data, "takagi", ceiling=bad)
