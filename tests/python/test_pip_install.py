# `pip install` of the clone (pyproject.toml, setup.py): into a fresh virtual environment,
# with Debian's setuptools and no build isolation and no package index, the package imports
# from any directory without PYTHONPATH, is the environment's copy (not the build tree's), and
# fits as the build tree's module does. Labels `python slow`: it configures and builds the
# module (mostly ccache hits when CTest passes the build's flags in ANISOFIT_PIP_CMAKE_ARGS).
import json
import os
import pathlib
import subprocess
import sys

from conftest import SOURCE_DIR

import anisofit

SCRIPT = """
import json, sys
import anisofit

def run():
    data = anisofit.synth("takagi", {"a": 0.1, "b": 0.3, "ks": 0.8, "kd": 0.1, "psi": 20.0},
                          "random", count=800, noise_rel=0.01, seed=7)
    result = anisofit.fit(data, "takagi", threads=1)
    return {"package": anisofit.__file__, "extension": anisofit._anisofit.__file__,
            "prefix": sys.prefix, "version": anisofit.__version__,
            "fit": json.loads(result.to_json())}
"""


def without_timing(fit):
    return {k: v for k, v in fit.items() if k not in ("seconds", "load_seconds", "stage_seconds")}


def test_pip_install_into_a_venv_gives_the_package_from_anywhere(tmp_path):
    # Property: the installed package is the venv's own copy (package, extension, stubs and
    # py.typed under its site-packages), reports the project's version, and fits a synthetic
    # set to the JSON the build tree's module writes for it, run from an unrelated folder.
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["CMAKE_ARGS"] = os.environ.get("ANISOFIT_PIP_CMAKE_ARGS", "")
    install = subprocess.run(
        [str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-index", str(SOURCE_DIR)],
        env=env, capture_output=True, text=True)
    assert install.returncode == 0, install.stdout[-4000:] + install.stderr[-4000:]

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    done = subprocess.run([str(venv / "bin" / "python"), "-c", SCRIPT + "json.dump(run(), sys.stdout)\n"], cwd=elsewhere, env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout)

    site = pathlib.Path(got["prefix"]).resolve()
    assert site == venv.resolve()
    package = pathlib.Path(got["package"]).resolve()
    extension = pathlib.Path(got["extension"]).resolve()
    assert package.is_relative_to(site) and extension.is_relative_to(site), got
    assert extension.parent == package.parent and extension.name.startswith("_anisofit")
    assert not package.is_relative_to(SOURCE_DIR.resolve()), package
    assert (package.parent / "__init__.pyi").is_file() and (package.parent / "py.typed").is_file()
    assert got["version"] == anisofit.__version__

    # The same fit with the module of the build tree (this process's).
    namespace = {}
    exec(SCRIPT, namespace)
    here = namespace["run"]()
    assert here["package"] != got["package"]
    assert without_timing(got["fit"]) == without_timing(here["fit"])
    assert abs(got["fit"]["invariants"]["a/c"] - 0.1) < 0.01
