# Ctrl-C during every long call (fit, compare, render, synth): a SIGINT sent to this process
# inside the call raises KeyboardInterrupt within 0.5 s of the signal, as the command line
# stops at once; nothing of the call is left running or returned. A fit's signal is raised by
# the fit itself at a named step (core/test_hooks.h), so that it falls inside the stage meant
# however fast the machine; the others, whose work lasts seconds, by a timer.
import json
import os
import signal
import threading
import time

import pytest

import anisofit

TRUTH = {"a": 0.1, "b": 0.3, "c": 1.0, "ks": 0.8, "kd": 0.1, "psi": 20.0}
LATENCY = 0.5  # seconds from the signal to the KeyboardInterrupt, at most


def seconds_to_stop(delay, call):
    """Runs call(), sending SIGINT to this process `delay` seconds in, and returns the seconds
    from the signal to the KeyboardInterrupt the call raised."""
    sent = []

    def send():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, send)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
        stopped = time.perf_counter()
    finally:
        timer.cancel()
        timer.join()
    assert sent, "the call raised KeyboardInterrupt before the signal was sent"
    return stopped - sent[0]


def test_render_stops_at_ctrl_c():
    # 2048 x 2048 pixels of 3 x 3 samples: about 38 million ray samples, seconds of work.
    lost = seconds_to_stop(0.3, lambda: anisofit.render("takagi", TRUTH, size=(2048, 2048),
                                                         samples=3))
    assert lost < LATENCY, lost


def test_synth_stops_at_ctrl_c():
    lost = seconds_to_stop(0.3, lambda: anisofit.synth("takagi", TRUTH, "random", count=2_500_000,
                                                        noise_rel=0.01, seed=3))
    assert lost < LATENCY, lost


def signal_at(step, call, monkeypatch):
    """Runs call() with the fit raising SIGINT at itself when it reaches `step`
    (core/test_hooks.h), and returns the exception it raised, if any."""
    monkeypatch.setenv("ANISOFIT_TEST_SIGNAL_AT", step)
    try:
        call()
    except KeyboardInterrupt as e:
        return e
    finally:
        monkeypatch.delenv("ANISOFIT_TEST_SIGNAL_AT")
    return None


@pytest.fixture(scope="module")
def held_psi_data():
    """Samples whose fit with psi held ends with the psi-free refit that tests the held psi."""
    return anisofit.synth("takagi", TRUTH, "random", count=3000, noise_rel=0.01, seed=2)


def fit_held_psi(data):
    return anisofit.fit(data, "takagi", free=(), residual="log", threads=1)


def test_fit_stops_at_ctrl_c_in_the_solve(held_psi_data, monkeypatch):
    # A signal as the polish starts stops the fit.
    assert isinstance(signal_at("fit: after starts", lambda: fit_held_psi(held_psi_data),
                                monkeypatch), KeyboardInterrupt)
    # The step is one the fit reaches: without the signal it ends, naming the stage.
    stages = [s["stage"] for s in json.loads(fit_held_psi(held_psi_data).to_json())["stage_seconds"]]
    assert "starts" in stages and stages.index("polish") == stages.index("starts") + 1, stages


def test_fit_stops_at_ctrl_c_in_the_refit_of_its_alternative(held_psi_data, monkeypatch):
    # The refit with psi free is a fit of its own inside the fit: a Ctrl-C there reaches the
    # caller as KeyboardInterrupt. (That the library stops there rather than take it for a
    # refit that failed and go on is FitDiagnostics.AnInterruptedRefitIsNotAFailedOne.)
    assert isinstance(signal_at("fit: after lambert refit",
                                lambda: fit_held_psi(held_psi_data), monkeypatch),
                      KeyboardInterrupt)
    stages = [s["stage"] for s in json.loads(fit_held_psi(held_psi_data).to_json())["stage_seconds"]]
    assert stages[-3:] == ["lambert refit", "psi-free refit", "ka-free refit"], stages
    # psi is held at 0 for scratches at 20 deg: its score test finds it, so the refit is made.
    warnings = json.loads(fit_held_psi(held_psi_data).to_json())["warnings"]
    assert "psi_held_misfits" in [w["code"] for w in warnings], warnings


def test_compare_stops_at_ctrl_c_while_fitting_and_while_writing_its_report(tmp_path):
    # The samples are made many enough that the comparison's fits last a second or more on
    # this machine, so that a signal half way through them falls inside them however fast the
    # machine is (the size is measured here, not assumed).
    options = dict(folds=2, models=["lambert", "takagi"], psi_free=False, threads=2)
    count = 200_000
    while True:
        data = anisofit.synth("takagi", TRUTH, "random", count=count, noise_rel=0.01, seed=4)
        start = time.perf_counter()
        anisofit.compare(data, **options)
        fitting = time.perf_counter() - start
        if fitting >= 1.0 or count >= 3_200_000:
            break
        count *= 2
    assert fitting >= 1.0, (count, fitting)
    lost = seconds_to_stop(0.5 * fitting, lambda: anisofit.compare(data, **options))
    assert lost < LATENCY, lost
    # Past the fits, the report's renders (1024 x 1024 pixels of 4 x 4 samples each) take
    # seconds: a Ctrl-C among them stops the report too, and leaves no report behind.
    out = tmp_path / "report"
    lost = seconds_to_stop(fitting + 0.3, lambda: anisofit.compare(
        data, out=out, render_size=1024, render_samples=4, **options))
    assert lost < LATENCY, lost
    assert not out.exists()
