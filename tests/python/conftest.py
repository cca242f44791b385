# Shared by the pytest files: where the command line and the repository are (CTest sets
# ANISOFIT_BINARY and ANISOFIT_SOURCE_DIR), and running the command line.
import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("ANISOFIT_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
BINARY = os.environ.get("ANISOFIT_BINARY", str(SOURCE_DIR / "build" / "anisofit"))


def run_cli(*args, check=True):
    """Runs `anisofit ARGS...`; returns the CompletedProcess (text)."""
    done = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"anisofit {' '.join(map(str, args))} failed:\n{done.stderr}")
    return done


def cli_json(*args):
    return json.loads(run_cli(*args).stdout)


@pytest.fixture
def source_dir():
    return SOURCE_DIR
