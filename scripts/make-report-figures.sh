#!/usr/bin/env bash
# Regenerates the figures of docs/report.md from a real demo run, and prints the demo's
# summary (the numbers quoted there).
#
#   bash scripts/make-report-figures.sh [path/to/anisofit]
#
# The binary defaults to build/anisofit. The report itself is written to a temporary
# directory and removed; only the two figures are copied into docs/figures/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/anisofit}"
bin="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"  # the demo runs in another directory
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

(cd "$work" && "$bin" demo)
cp "$work/anisofit-demo/residuals.png" "$root/docs/figures/report-residuals.png"
cp "$work/anisofit-demo/cylinder.png" "$root/docs/figures/report-cylinder.png"
echo "copied residuals.png and cylinder.png into $root/docs/figures/" >&2
