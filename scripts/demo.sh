#!/usr/bin/env bash
# Installs the dependencies, builds anisofit and runs the main job: the model comparison of
# the bundled brushed-metal dataset, written to ./anisofit-demo/ (report.html inside).
# Usage: bash scripts/demo.sh [extra arguments for `anisofit demo`]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bash "$here/scripts/install-deps.sh"
source "$here/scripts/build-env.sh"
configure_build build -DCMAKE_BUILD_TYPE=Release
cmake --build "$here/build" -j"$(nproc)" --target anisofit
"$here/build/anisofit" demo "$@"
