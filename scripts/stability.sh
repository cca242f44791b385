#!/usr/bin/env bash
# Regenerates the stability map: docs/stability.md (the tables) and
# docs/figures/stability.svg (the chart), both from one run of `anisofit stability`.
# Usage: bash scripts/stability.sh [SEEDS [JOBS]]   (defaults: 10 seeds, 2 fits at once)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="${1:-10}"
jobs="${2:-2}"
if [ ! -x build/anisofit ]; then
  source scripts/build-env.sh
  configure_build build -DANISOFIT_WERROR=ON
fi
cmake --build build -j"$jobs" --target anisofit
mkdir -p docs/figures
./build/anisofit stability --seeds "$seeds" --jobs "$jobs" --false-alarms 100 \
  --doc docs/stability.md --chart docs/figures/stability.svg
