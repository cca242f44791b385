# Every member of the model family (lambert, takagi-iso, takagi, ohira) where a function takes
# a model: eval, render, synth, param_names, export, tabulate. A fit's model and params are
# accepted as they are, each member evaluates as the rule of brdf/family.h says (takagi-iso
# is takagi with b = a, lambert has no lobe), and an unknown model names the members.
import numpy as np
import pytest

import anisofit
from conftest import run_cli

MEMBERS = ["lambert", "takagi-iso", "takagi", "ohira"]
THETA_O = np.linspace(0.0, 88.0, 45)


@pytest.fixture(scope="module")
def data():
    truth = {"a": 0.15, "b": 0.3, "c": 1.0, "ks": 0.8, "kd": 0.1, "psi": 10.0}
    return anisofit.synth("takagi", truth, "random", count=1200, noise_rel=0.01, seed=8)


@pytest.mark.parametrize("member", MEMBERS)
def test_a_fit_of_each_member_evaluates_by_its_name_and_params(data, member):
    # Property: eval(r.model, r.params, ...) is r.eval(...) for a fit of every member (to
    # rounding: params gives psi in degrees, the fit holds it in radians), and its params are param_names(member), in order, but ka (held at 0 unless
    # freed).
    r = anisofit.fit(data, member)
    assert r.model == member
    names = anisofit.param_names(member)
    assert list(r.params) == [n for n in names if n != "ka"]
    by_name = anisofit.eval(r.model, r.params, 35.0, 5.0, THETA_O, 190.0)
    fitted = r.eval(35.0, 5.0, THETA_O, 190.0)
    for x, y in zip(by_name, fitted):
        np.testing.assert_allclose(x, y, rtol=1e-13, atol=0)


def test_takagi_iso_is_takagi_with_b_equal_to_a():
    # Property: takagi-iso evaluates and renders as takagi with b = a (and no psi).
    iso = {"a": 0.3, "c": 1.2, "ks": 0.7, "kd": 0.05}
    full = dict(iso, b=0.3)
    for x, y in zip(anisofit.eval("takagi-iso", iso, 50.0, 0.0, THETA_O, 180.0, jacobian=True),
                    anisofit.eval("takagi", full, 50.0, 0.0, THETA_O, 180.0, jacobian=True)):
        assert np.array_equal(x, y)
    size = dict(size=(24, 20), samples=1)
    assert np.array_equal(anisofit.render("takagi-iso", iso, **size), anisofit.render("takagi", full, **size))
    assert anisofit.param_names("takagi-iso") == ["a", "c", "ks", "kd", "ka"]
    with pytest.raises(ValueError, match="model takagi-iso has no parameter 'b'.*b = a"):
        anisofit.eval("takagi-iso", full, 50.0, 0.0, 30.0, 180.0)
    with pytest.raises(ValueError, match="model takagi-iso has no parameter 'psi'"):
        anisofit.render("takagi-iso", dict(iso, psi=30.0), **size)


def test_lambert_has_no_lobe():
    # Property: lambert's BRDF is its kd at every geometry (intensity kd cos theta_i + ka),
    # its render is takagi's with ks = 0, and a lobe parameter is refused.
    brdf, intensity = anisofit.eval("lambert", {"kd": 0.25}, 30.0, 0.0, THETA_O, 180.0)
    assert np.allclose(brdf, 0.25, rtol=1e-15) and np.allclose(intensity, 0.25 * np.cos(np.radians(30.0)))
    size = dict(size=(24, 20), samples=1)
    assert np.array_equal(anisofit.render("lambert", {"kd": 0.25}, **size),
                          anisofit.render("takagi", {"ks": 0.0, "kd": 0.25}, **size))
    assert anisofit.param_names("lambert") == ["kd", "ka"]
    assert anisofit.param_defaults("lambert") == {"kd": 0.0, "ka": 0.0}
    with pytest.raises(ValueError, match="model lambert has no parameter 'ks'.*no specular lobe"):
        anisofit.eval("lambert", {"ks": 1.0}, 30.0, 0.0, 30.0, 180.0)
    samples = anisofit.synth("lambert", {"kd": 0.2}, "grid", theta_step=30, phi_step=90, seed=1)
    assert np.allclose(samples.brdf, 0.2)


def test_an_unknown_model_lists_the_members(tmp_path):
    # Property: every function that takes a model refuses an unknown one with ValueError
    # naming all four members.
    message = "unknown model 'phong'.*lambert, takagi-iso, takagi, ohira"
    calls = [
        lambda: anisofit.eval("phong", {}, 30, 0, 30, 180),
        lambda: anisofit.render("phong", {}, size=(8, 8)),
        lambda: anisofit.synth("phong", {}, "random", count=10),
        lambda: anisofit.param_names("phong"),
        lambda: anisofit.param_defaults("phong"),
        lambda: anisofit.jacobian_columns("phong"),
        lambda: anisofit.export(model="phong", to="pbrt", out=tmp_path / "m.pbrt"),
        lambda: anisofit.tabulate(model="phong", utia=tmp_path / "t.bin"),
    ]
    for call in calls:
        with pytest.raises(ValueError, match=message):
            call()
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("member", ["lambert", "takagi-iso"])
def test_export_and_tabulate_take_every_member(tmp_path, data, member):
    # Property: a member's fit and the member by name with the same params export and
    # tabulate alike, and as the command line does from the fit's file.
    r = anisofit.fit(data, member)
    fit_file = tmp_path / "fit.json"
    fit_file.write_text(r.to_json())
    named = anisofit.export(model=member, params=r.params, to="mitsuba", out=tmp_path / "n.xml")
    fitted = anisofit.export(r, to="mitsuba", out=tmp_path / "f.xml")
    run_cli("export", fit_file, "--to", "mitsuba", "--out", tmp_path / "c.xml")
    from_file = anisofit.export(fit_file, to="mitsuba", out=tmp_path / "p.xml")
    assert (tmp_path / "p.xml").read_bytes() == (tmp_path / "c.xml").read_bytes()
    assert named["model"] == fitted["model"] == member
    assert named["exact"] == fitted["exact"] == (member == "lambert")
    assert named["alpha_u"] == pytest.approx(fitted["alpha_u"], rel=1e-9) if member != "lambert" else named["alpha_u"] is None
    anisofit.tabulate(model=member, params=r.params, utia=tmp_path / "n.bin")
    anisofit.tabulate(r, utia=tmp_path / "f.bin")
    assert (tmp_path / "n.bin").read_bytes() == (tmp_path / "f.bin").read_bytes()
