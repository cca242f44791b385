#!/usr/bin/env bash
# Installs the dependencies, builds anisofit with warnings as errors, and runs the whole test
# suite with CTest. Usage: bash scripts/test.sh [--sanitize]
#   --sanitize   build in build-asan/ with AddressSanitizer + UndefinedBehaviorSanitizer
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build_dir=build
extra=()
ctest_extra=()
if [ "${1:-}" = "--sanitize" ]; then
  build_dir=build-asan
  extra=(-DANISOFIT_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANISOFIT_BUILD_BENCH=OFF)
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export ANISOFIT_SANITIZED=1
  ctest_extra=(-LE stability)  # the stability sweep: hundreds of fits, run by the plain pass
fi
cmake -S . -B "$build_dir" -DANISOFIT_WERROR=ON "${extra[@]}"
cmake --build "$build_dir" -j"$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" "${ctest_extra[@]}"
