#!/usr/bin/env bash
# Regenerates the figures of docs/report.md from a real demo run, and prints the demo's
# summary (the numbers quoted there):
#   docs/figures/report-residuals.svg   the residual maps (the report's own SVG)
#   docs/figures/report-cylinder.png    the page's scene section: the cylinder under every model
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

(cd "$work" && "$bin" demo) | tee "$work/summary.txt"
cp "$work/anisofit-demo/residuals.svg" "$root/docs/figures/report-residuals.svg"
# The page is shown in a frame of the window's size: a headless screenshot of a page opened
# at a fragment (#scene) comes out blank, a frame scrolled to it does not. The frame's page
# is named report.html, so the screenshots show the title a reader sees.
shot() {  # shot WIDTH HEIGHT FRAGMENT OUTPUT
  printf '<!DOCTYPE html><html><body style="margin:0"><iframe src="anisofit-demo/report.html%s" style="width:%spx;height:%spx;border:0"></iframe></body></html>\n' \
    "$3" "$1" "$2" > "$work/shot.html"
  "$browser" --no-sandbox --disable-gpu --headless --hide-scrollbars --virtual-time-budget=3000 \
    --window-size="$1,$2" --screenshot="$4" "file://$work/shot.html" > /dev/null 2>&1
}
shot 1400 1000 "" "$root/docs/figures/report-1400.png"
shot 400 900 "" "$root/docs/figures/report-400.png"
shot 1400 760 "#scene" "$root/docs/figures/report-cylinder.png"
rm -f "$root/docs/figures/report-residuals.png"
echo "wrote report-residuals.svg, report-cylinder.png, report-1400.png and report-400.png" \
  "into $root/docs/figures/" >&2
