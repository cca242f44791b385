# Ctrl-C during every long call (fit, compare, render, synth): a SIGINT sent to this process
# at a known moment inside the call raises KeyboardInterrupt within 0.5 s of the signal, as the
# command line stops at once; nothing of the call is left running or returned.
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


@pytest.fixture(scope="module")
def slow_fit():
    """Samples whose fit with psi held (log residuals, one thread: the general loop) lasts long
    enough that its last stage, the psi-free refit that tests the held psi, takes 0.8 s or
    more; with the stage times of that fit, each stage's (start, seconds). A signal sent 30 %
    into that stage falls inside it in a later run that is up to a quarter faster (a shared
    machine's runs differ by that much)."""
    count = 200_000
    while True:
        data = anisofit.synth("takagi", TRUTH, "random", count=count, noise_rel=0.01, seed=2)
        result = anisofit.fit(data, "takagi", free=(), residual="log", threads=1)
        stages, start = {}, 0.0
        for s in json.loads(result.to_json())["stage_seconds"]:
            stages[s["stage"]] = (start, s["seconds"])
            start += s["seconds"]
        if stages["psi-free refit"][1] >= 0.8 or count >= 6_400_000:
            return data, stages
        count *= 2


def fit_held_psi(data):
    return anisofit.fit(data, "takagi", free=(), residual="log", threads=1)


def test_fit_stops_at_ctrl_c_in_the_solve(slow_fit):
    data, stages = slow_fit
    start, seconds = stages["polish"]
    lost = seconds_to_stop(start + 0.5 * seconds, lambda: fit_held_psi(data))
    assert lost < LATENCY, lost


def test_fit_stops_at_ctrl_c_in_the_refit_of_its_alternative(slow_fit):
    # The refit with psi free is a fit of its own inside the fit: a Ctrl-C there stops the
    # whole fit (it is not taken for a refit that failed, which the fit would go on without).
    data, stages = slow_fit
    start, seconds = stages["psi-free refit"]
    assert seconds >= 0.8, stages
    lost = seconds_to_stop(start + 0.3 * seconds, lambda: fit_held_psi(data))
    assert lost < LATENCY, lost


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
