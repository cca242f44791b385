# Bad input raises ValueError (parameters, data, options) or OSError (files) with the message
# the command line prints, and never takes the interpreter down.
import os
import struct
import subprocess
import sys
import time

import numpy as np
import pytest

import anisofit

T = {"a": 0.1, "b": 0.3}


def good_arrays(n=5):
    return [np.full(n, 30.0), np.zeros(n), np.full(n, 40.0), np.full(n, 180.0), np.ones(n)]


def test_dataset_refuses_wrong_shapes():
    ti, pi, to, po, f = good_arrays()
    with pytest.raises(ValueError, match=r"theta_o has shape \(4,\).*same length"):
        anisofit.Dataset(ti, pi, to[:4], po, f)
    with pytest.raises(ValueError, match=r"brdf has shape \(5, 2\)"):
        anisofit.Dataset(ti, pi, to, po, np.ones((5, 2)))
    with pytest.raises(ValueError, match=r"sigma has shape"):
        anisofit.Dataset(ti, pi, to, po, f, sigma=np.ones(4))
    with pytest.raises(ValueError, match=r"phi_i has shape \(5, 1\)"):
        anisofit.Dataset(ti, pi[:, None], to, po, f)
    with pytest.raises(ValueError, match="no samples"):
        anisofit.Dataset([], [], [], [], [])
    with pytest.raises(ValueError, match="expected an array of numbers"):
        anisofit.Dataset(ti, pi, to, po, ["x"] * 5)


def test_dataset_refuses_nan_and_out_of_range_values_by_index():
    ti, pi, to, po, f = good_arrays()
    f[3] = np.nan
    with pytest.raises(ValueError, match=r"brdf\[3\] = nan: values must be finite"):
        anisofit.Dataset(ti, pi, to, po, f)
    ti2 = ti.copy()
    ti2[1] = 95.0
    with pytest.raises(ValueError, match=r"theta_i\[1\] = 95: polar angles must be in \[0, 90\]"):
        anisofit.Dataset(ti2, pi, to, po, np.ones(5))
    with pytest.raises(ValueError, match=r"sigma\[0\] = 0: sigma must be finite and > 0"):
        anisofit.Dataset(ti, pi, to, po, np.ones(5), sigma=np.zeros(5))


def test_unknown_model_or_parameter():
    with pytest.raises(ValueError, match="unknown model 'phong'"):
        anisofit.eval("phong", {}, 30, 0, 30, 180)
    with pytest.raises(ValueError, match="unknown parameter 'x' for model takagi"):
        anisofit.eval("takagi", {"x": 1.0}, 30, 0, 30, 180)
    with pytest.raises(ValueError, match="parameter 'a' must be > 0, got -1"):
        anisofit.eval("takagi", {"a": -1.0}, 30, 0, 30, 180)
    with pytest.raises(ValueError, match="must be finite"):
        anisofit.eval("takagi", {"a": float("nan")}, 30, 0, 30, 180)
    with pytest.raises(ValueError, match="expected a dict"):
        anisofit.eval("takagi", [0.1, 0.3], 30, 0, 30, 180)
    data = anisofit.synth("takagi", T, "grid", theta_step=30, phi_step=90, seed=1)
    with pytest.raises(ValueError, match="unknown model 'phong'"):
        anisofit.fit(data, "phong")
    with pytest.raises(ValueError, match="free 'c': c and ks cannot both be free"):
        anisofit.fit(data, "takagi", free=("c",))
    with pytest.raises(ValueError, match="isotropic"):
        anisofit.fit(data, "takagi-iso", free=("psi",))
    # init names the model lacks are refused as the command line's --init refuses them.
    with pytest.raises(ValueError, match=r"init a: model ohira has no parameter 'a' "
                                         r"\(its parameters: p q r ks kd ka psi\)"):
        anisofit.fit(data, "ohira", init={"a": 0.1})
    with pytest.raises(ValueError, match="model lambert has no parameter 'psi'"):
        anisofit.fit(data, "lambert", init={"psi": 10})
    with pytest.raises(ValueError, match="loss"):
        anisofit.fit(data, "takagi", loss="quadratic")
    with pytest.raises(ValueError, match="count does not apply to design 'grid'"):
        anisofit.synth("takagi", T, "grid", count=10)
    with pytest.raises(ValueError, match="unknown option 'noise'"):
        anisofit.synth("takagi", T, "random", noise=0.1)
    with pytest.raises(ValueError, match="folds: 1 holds nothing out"):
        anisofit.compare(data, folds=1)
    with pytest.raises(ValueError, match="folds: -2 must be 0"):
        anisofit.compare(data, folds=-2)


def test_parameters_outside_the_range_are_refused_and_huge_ones_are_exact():
    # docs/models.md, "Parameter ranges": the one check of brdf/params.h, with its sentence.
    with pytest.raises(ValueError, match=r"the shape ratio a/c = 1e-60 must be within \[1e-50"):
        anisofit.eval("takagi", {"a": 1e-60}, 30, 0, 30, 180)
    with pytest.raises(ValueError, match=r"ks times r \(10 x 1e\+300\) must be at most 1e\+300"):
        anisofit.eval("ohira", {"p": 1e299, "q": 2e299, "r": 1e300, "ks": 10}, 30, 0, 30, 180)
    with pytest.raises(ValueError, match=r"parameter 'a' must be within \[1e-307"):
        anisofit.render("takagi", {"a": 1e308, "b": 1e308, "c": 1e308}, size=(8, 8))
    # Inside the range a huge model is evaluated exactly (the peak 2 ks c at H = N) ...
    brdf, intensity = anisofit.eval("takagi", {"a": 1e160, "b": 1e160, "c": 1e160, "ks": 1e-7},
                                    30, 0, 30, 180)
    assert intensity == pytest.approx(2e153, rel=1e-15)
    # ... and a BRDF that overflows a hair from grazing is an error, not an infinity.
    with pytest.raises(ValueError, match="flat index 1 .* is not a finite number"):
        anisofit.eval("takagi", {"ka": 1e300}, [30, 89.99999999999], 0, 30, 180)


def test_bad_angles_for_eval():
    with pytest.raises(ValueError, match=r"theta_i at flat index 1 is 95 deg"):
        anisofit.eval("takagi", T, [30, 95], 0, 30, 180)
    with pytest.raises(ValueError, match="phi_o at flat index 0 is nan"):
        anisofit.eval("takagi", T, 30, 0, 30, float("nan"))
    with pytest.raises(ValueError, match="cannot be broadcast"):
        anisofit.eval("takagi", T, np.zeros(3), np.zeros(4), 30, 180)


def test_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read sample file"):
        anisofit.load(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("theta_i,phi_i,theta_o,phi_o,brdf\n30,0,30,180,1\n30,0,95,180,1\n")
    with pytest.raises(ValueError, match=r"bad\.csv:3:6: column 'theta_o': '95' is outside"):
        anisofit.load(bad)
    with pytest.raises(ValueError, match="format"):
        anisofit.load(bad, format="merl-binary")
    not_a_dir = tmp_path / "file"
    not_a_dir.write_text("x")
    data = anisofit.synth("takagi", T, "grid", theta_step=30, phi_step=90, seed=1)
    with pytest.raises(NotADirectoryError, match="exists and is not a directory"):
        anisofit.compare(data, out=not_a_dir)
    with pytest.raises(OSError, match="cannot"):
        data.to_csv(tmp_path / "no" / "such" / "dir.csv")
    with pytest.raises(ValueError, match="out of range"):
        data.subset([0, len(data)])


def test_memory_exhaustion_is_a_memory_error_with_the_size(tmp_path):
    # A MERL table of 1000 x 1000 x 100 cells is 2.4 GB (a sparse file: the size without the
    # disk space); loaded in a child Python with 1 GiB of address space it is a MemoryError
    # saying how much was asked for and what for.
    big = tmp_path / "big.binary"
    big.write_bytes(struct.pack("<3i", 1000, 1000, 100))
    os.truncate(big, 12 + 3 * 1000 * 1000 * 100 * 8)
    child = (
        "import resource, sys\n"
        "resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))\n"
        "import anisofit\n"
        "try:\n"
        "    anisofit.load(sys.argv[1])\n"
        "except MemoryError as e:\n"
        "    print('MemoryError:', e)\n"
    )
    done = subprocess.run([sys.executable, "-c", child, str(big)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "MemoryError: out of memory: could not allocate 2.4 GB for the table of" in done.stdout


def test_arrays_are_read_only_views():
    data = anisofit.synth("takagi", T, "grid", theta_step=30, phi_step=90, seed=1)
    theta = data.theta_i
    with pytest.raises(ValueError, match="read-only"):
        theta[0] = 1.0
    # A view: the same memory every time, kept alive by the array after the dataset goes.
    assert np.shares_memory(theta, data.theta_i)
    first = float(theta[0])
    del data
    assert theta[0] == first


def test_arrays_numpy_cannot_copy_are_refused_not_a_crash():
    # np.broadcast_to makes a view of any size from one number: 2^40 angles would be 8 TiB as
    # an array. eval and Dataset read such views where they are and refuse what they cannot
    # hold with the size (MemoryError), in a child Python so that a crash shows as one.
    child = (
        "import numpy as np, anisofit\n"
        "huge = np.broadcast_to(np.float64(30.0), (1 << 40,))\n"
        "for call in (lambda: anisofit.eval('takagi', {}, huge, 0.0, 30.0, 180.0),\n"
        "             lambda: anisofit.Dataset(huge, huge, huge, huge, huge)):\n"
        "    try:\n"
        "        call()\n"
        "    except MemoryError as e:\n"
        "        print('MemoryError:', e)\n"
    )
    done = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True)
    assert done.returncode == 0, (done.returncode, done.stderr)
    lines = done.stdout.splitlines()
    assert len(lines) == 2, done.stdout
    assert lines[0].startswith("MemoryError: out of memory: could not allocate 35.2 TB for the "
                               "angles of 1099511627776 geometries"), lines[0]
    assert lines[1].startswith("MemoryError: out of memory: could not allocate"), lines[1]
    # A broadcast view that fits is read as numpy would copy it: the same values.
    theta = np.broadcast_to(np.linspace(0.0, 80.0, 5)[:, None], (5, 3))
    phi = np.broadcast_to(np.array([0.0, 45.0, 90.0]), (5, 3))
    brdf, _ = anisofit.eval("takagi", T, theta, phi, 30.0, 180.0)
    expected, _ = anisofit.eval("takagi", T, np.ascontiguousarray(theta),
                                np.ascontiguousarray(phi), 30.0, 180.0)
    np.testing.assert_array_equal(brdf, expected)
    view = np.broadcast_to(np.float64(30.0), (4,))
    data = anisofit.Dataset(view, np.arange(4.0)[::-1], view, np.full(4, 180.0), view[::2].repeat(2))
    np.testing.assert_array_equal(data.phi_i, [3.0, 2.0, 1.0, 0.0])
    np.testing.assert_array_equal(data.brdf, np.full(4, 30.0))


def test_compare_refuses_more_folds_than_samples_at_once():
    # As the command line: each fold needs at least one sample (before, 10^6 folds of 500
    # samples were 10^6 refits, for hours).
    data = anisofit.synth("takagi", T, "random", count=500, seed=1)
    start = time.perf_counter()
    with pytest.raises(ValueError, match="folds: 1000000 is more than the 500 samples: each fold "
                                         "needs at least one sample"):
        anisofit.compare(data, folds=10**6)
    assert time.perf_counter() - start < 1.0
    assert len(anisofit.compare(data, folds=500, models=["lambert"], psi_free=False).candidates) == 1


def test_render_refuses_what_the_command_line_refuses():
    # Pixels beyond a 32-bit float (a model within the parameter ranges, ks c = 1e300) ...
    with pytest.raises(ValueError, match="more than a 32-bit float holds"):
        anisofit.render("takagi", {"ks": 1e300}, size=(16, 16))
    # ... a job past the limits of `anisofit render` without force (refused before any work) ...
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"this render asks for 1\.1e\+12 ray samples .*"
                                         r"or force=True"):
        anisofit.render("takagi", {}, size=(16384, 16384), samples=64)
    assert time.perf_counter() - start < 1.0
    # ... directions from +y beyond [0, 180], backgrounds a float cannot hold, sizes that are
    # not whole pixels.
    with pytest.raises(ValueError, match=r"light: theta is measured from the \+y axis and must "
                                         r"be in \[0, 180\] degrees, got 200"):
        anisofit.render("takagi", {}, light=(200.0, 0.0), size=(8, 8))
    with pytest.raises(ValueError, match=r"view: theta .* got -1"):
        anisofit.render("takagi", {}, view=(-1.0, 0.0), size=(8, 8))
    with pytest.raises(ValueError, match=r"background: a linear value in \[0, 1e\+30\], got 1e\+300"):
        anisofit.render("takagi", {}, background=1e300, size=(8, 8))
    with pytest.raises(ValueError, match=r"background: a linear value in .* got -1"):
        anisofit.render("takagi", {}, background=(0.0, -1.0, 0.0), size=(8, 8))
    with pytest.raises(ValueError, match="whole pixels, got 1e"):
        anisofit.render("takagi", {}, size=(1e20, 8))
    with pytest.raises(ValueError, match="samples per pixel axis must be between 1 and 64"):
        anisofit.render("takagi", {}, size=(8, 8), samples=65)


def test_load_refuses_angles_that_cannot_be_radians_and_reads_degrees_when_told(tmp_path):
    # An ALTA file in degrees (its format's unit is radians) is refused where it first shows,
    # naming the option; angles="degrees" is the command line's --angles degrees.
    alta = tmp_path / "deg.alta"
    alta.write_text("#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n0 0 1 0 0.5\n30 10 60 200 0.75\n")
    with pytest.raises(ValueError, match=r"deg\.alta:4: field 1: polar angle 30 is beyond pi, .*"
                                         r"--angles degrees"):
        anisofit.load(alta)
    data = anisofit.load(alta, angles="degrees")
    assert len(data) == 2
    np.testing.assert_allclose(data.theta_i, [0.0, 30.0], atol=1e-9)
    assert any("angles read as degrees" in w for w in data.warnings)
    csv = tmp_path / "s.csv"
    csv.write_text("theta_i,phi_i,theta_o,phi_o,brdf\n30,0,30,180,1\n")
    with pytest.raises(ValueError, match="applies to ALTA and ASTM files only, not to csv"):
        anisofit.load(csv, angles="degrees")
    with pytest.raises(ValueError, match="unknown --angles 'grad'"):
        anisofit.load(alta, angles="grad")
