#!/usr/bin/env bash
# Builds the speed benchmark (Release, warnings as errors) in build-bench/ and runs it: the
# table of docs/performance.md on stdout, the chart to docs/figures/speed_accuracy.svg, and the
# phase breakdown of the production fitter at the largest size.
# Usage: bash scripts/bench.sh [extra fit_bench arguments, e.g. --repeats 5]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DANISOFIT_WERROR=ON \
  -DANISOFIT_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j2 --target fit_bench
./build-bench/fit_bench --sizes 10000,100000,1000000 --repeats 5 \
  --chart docs/figures/speed_accuracy.svg --profile "$@"
