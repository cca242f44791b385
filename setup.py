"""`pip install .`: the anisofit Python package, its extension built by the project's CMake.

The build configures a CMake build folder (build-pip/ in the clone, or $ANISOFIT_PIP_BUILD_DIR)
with the tests and benchmarks off, builds the module target anisofit_python only, and puts
python/anisofit/ (__init__.py, __init__.pyi, py.typed) and the built _anisofit*.so in the
wheel. The module is built for the interpreter that runs pip (-DPython3_EXECUTABLE). As
scripts/build-env.sh does, ccache is the compiler launcher and mold the linker when they are
installed; $CMAKE_ARGS adds arguments to the configure (e.g. -DCMAKE_BUILD_TYPE=Debug), and
$CMAKE_BUILD_PARALLEL_LEVEL sets the jobs. Docs: docs/python.md "Getting it".
"""

import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def project_version():
    """The version of CMakeLists.txt's project(), the one the module reports."""
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"project\(anisofit\s+VERSION\s+([0-9.]+)", text)
    if not match:
        raise RuntimeError("CMakeLists.txt: no project(anisofit VERSION x.y.z)")
    return match.group(1)


class CMakeExtension(Extension):
    """The extension anisofit._anisofit, built by CMake's target anisofit_python."""

    def __init__(self):
        super().__init__("anisofit._anisofit", sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        if shutil.which("cmake") is None:
            raise RuntimeError("anisofit needs CMake to build (bash scripts/install-deps.sh)")
        build_dir = pathlib.Path(os.environ.get("ANISOFIT_PIP_BUILD_DIR", ROOT / "build-pip"))
        env = dict(os.environ)
        args = [
            "-DCMAKE_BUILD_TYPE=Release",
            "-DANISOFIT_BUILD_TESTS=OFF",
            "-DANISOFIT_BUILD_BENCH=OFF",
            "-DANISOFIT_PYTHON=ON",
            f"-DPython3_EXECUTABLE={sys.executable}",
        ]
        if shutil.which("ninja") and not (build_dir / "CMakeCache.txt").exists():
            args += ["-G", "Ninja"]
        if shutil.which("ccache"):
            args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
            # Paths relative to the clone's parent, so that another build of the same sources
            # (build/ of this clone, or another clone beside it) is a cache hit.
            env.setdefault("CCACHE_BASEDIR", str(ROOT.parent))
            env.setdefault("CCACHE_NOHASHDIR", "1")
        if shutil.which("mold"):
            args += ["-DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=mold", "-DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=mold"]
        args += shlex.split(env.get("CMAKE_ARGS", ""))
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build_dir), *args], env=env, check=True)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "anisofit_python"], env=env,
                       check=True)
        built = sorted((build_dir / "python" / "anisofit").glob("_anisofit*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one _anisofit*.so in {build_dir}/python/anisofit, found {built}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    name="anisofit",
    version=project_version(),
    description="Fit anisotropic reflection models (Takagi's microfacet ellipsoid, Ohira's "
    "intensity ellipsoid) to gonioreflectometer samples",
    long_description=(ROOT / "docs" / "python.md").read_text(),
    long_description_content_type="text/markdown",
    python_requires=">=3.9",
    install_requires=["numpy"],
    packages=["anisofit"],
    package_dir={"anisofit": "python/anisofit"},
    package_data={"anisofit": ["__init__.pyi", "py.typed"]},
    ext_modules=[CMakeExtension()],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
