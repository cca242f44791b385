# Sourced by the build scripts: how every build of the project is configured, and the
# sanitizer build that the sanitized test pass and the fuzzers both use.
#   Ninja when it is installed (scripts/install-deps.sh installs it), else Make; a build
#     folder configured before keeps the generator it has;
#   ccache as the compiler launcher when it is installed (a rebuild of unchanged sources is a
#     cache hit, even from another clone beside this one: CCACHE_BASEDIR is the clone's parent);
#   mold as the linker when it is installed (without RELRO: see below).
# shellcheck shell=bash
ANISOFIT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ANISOFIT_TOOL_ARGS=()
if command -v ccache > /dev/null; then
  ANISOFIT_TOOL_ARGS+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(dirname "$ANISOFIT_ROOT")}"
  export CCACHE_NOHASHDIR=1
fi
# Debian 12's mold (1.10) can lay out the read-only-after-relocation segment of a large
# static link so that it starts at an unmapped address, and the loader then refuses the
# binary ("cannot apply additional memory protection after relocation"): seen on a test
# binary whose size happened to fall that way. -z norelro leaves that segment out of the
# build trees' binaries (an installed build, configured without this script, keeps it).
if command -v mold > /dev/null; then
  ANISOFIT_TOOL_ARGS+=("-DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=mold -Wl,-z,norelro"
                       "-DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=mold -Wl,-z,norelro"
                       "-DCMAKE_CXX_LINKER_LAUNCHER=$ANISOFIT_ROOT/scripts/link-retry.sh")
fi

# configure_build DIR [CMAKE_ARGS...]: configures DIR (a folder of the clone) from the clone.
configure_build() {
  local dir=$1
  shift
  local generator=()
  if [ ! -f "$ANISOFIT_ROOT/$dir/CMakeCache.txt" ] && command -v ninja > /dev/null; then
    generator=(-G Ninja)
  fi
  cmake -S "$ANISOFIT_ROOT" -B "$ANISOFIT_ROOT/$dir" "${generator[@]}" "${ANISOFIT_TOOL_ARGS[@]}" \
    "$@" > /dev/null
}

# The sanitizer build, build-asan/: clang with AddressSanitizer and UndefinedBehaviorSanitizer
# at -O1 with line tables (enough for a sanitizer's stack trace), the libFuzzer coverage in
# every library so that the same objects serve the fuzz targets (scripts/fuzz.sh), no
# benchmarks and no Python module (an instrumented extension cannot load into python3).
ANISOFIT_SANITIZED_DIR=build-asan
configure_sanitized() {
  CC=clang CXX=clang++ configure_build "$ANISOFIT_SANITIZED_DIR" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
    -DANISOFIT_SANITIZE=ON -DANISOFIT_FUZZ=ON -DANISOFIT_BUILD_BENCH=OFF -DANISOFIT_PYTHON=OFF "$@"
}
