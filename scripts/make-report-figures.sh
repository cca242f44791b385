#!/usr/bin/env bash
# Regenerates the figures of docs/report.md from a real demo run, and prints the demo's
# summary (the numbers quoted there):
#   docs/figures/report-residuals.svg   the residual maps (the report's own SVG)
#   docs/figures/report-cylinder.png    the brushed cylinder under every candidate
#   docs/figures/report-1400.png        the top of the page in a 1400 px wide browser
#   docs/figures/report-400.png         the same on a phone, 400 px wide
# Screenshots come from Debian's chromium-headless-shell (or chromium), as a reader sees it.
#
#   bash scripts/make-report-figures.sh [path/to/anisofit]
#
# The binary defaults to build/anisofit. The report itself is written to a temporary
# directory and removed; only the figures are copied into docs/figures/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/anisofit}"
bin="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"  # the demo runs in another directory
browser="$(command -v chromium-headless-shell || command -v chromium || true)"
if [ -z "$browser" ]; then
  echo "make-report-figures: no chromium-headless-shell or chromium (scripts/install-deps.sh)" >&2
  exit 1
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

(cd "$work" && "$bin" demo)
cp "$work/anisofit-demo/residuals.svg" "$root/docs/figures/report-residuals.svg"
cp "$work/anisofit-demo/cylinder.png" "$root/docs/figures/report-cylinder.png"
for size in 1400x1000 400x900; do
  "$browser" --no-sandbox --disable-gpu --headless --hide-scrollbars \
    --window-size="${size/x/,}" --screenshot="$root/docs/figures/report-${size%x*}.png" \
    "file://$work/anisofit-demo/report.html" > /dev/null 2>&1
done
rm -f "$root/docs/figures/report-residuals.png"
echo "wrote report-residuals.svg, report-cylinder.png, report-1400.png and report-400.png" \
  "into $root/docs/figures/" >&2
