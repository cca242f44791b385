#!/usr/bin/env bash
# Installs the dependencies, builds anisofit with warnings as errors, and runs the whole test
# suite with CTest. Usage: bash scripts/test.sh [--sanitize] [CTEST_ARGS...]
#   --sanitize   build in build-asan/ with clang, AddressSanitizer + UndefinedBehaviorSanitizer
#                (scripts/build-env.sh), and run every suite that exercises memory: the suites
#                labelled `slow` (the stability sweep and the fitter's statistical suites:
#                the same fits, hundreds of times; the batch, progress and report-swap
#                suites: whole comparisons checked for their files and lines) run in the
#                plain pass only
#   CTEST_ARGS   passed to ctest, e.g. -L unit (docs/architecture.md "Tests")
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
source scripts/build-env.sh
ctest_extra=()
if [ "${1:-}" = "--sanitize" ]; then
  shift
  build_dir=$ANISOFIT_SANITIZED_DIR
  configure_sanitized -DANISOFIT_WERROR=ON
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export ANISOFIT_SANITIZED=1
  ctest_extra=(-LE slow)
else
  build_dir=build
  configure_build "$build_dir" -DANISOFIT_WERROR=ON
fi
cmake --build "$build_dir" -j"$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" "${ctest_extra[@]}" "$@"
