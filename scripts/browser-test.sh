#!/usr/bin/env bash
# The demo report in a real browser (Debian's chromium-headless-shell, or chromium): loads
# report.html headless at a phone's width (400 px) and a laptop's (1400 px) and fails unless
#   - no console message comes from the page (errors, refused loads: the page's
#     Content-Security-Policy forbids every request, so any attempt to reach the network is
#     refused and reported on the console), and the page names no http(s) resource;
#   - the page does not scroll sideways (document width <= viewport width);
#   - every figure's charts and renders are laid out with a non-zero size;
#   - the verdict box lies within the first screen (above the fold).
# A probe page beside the report loads it in an iframe of each size and measures it; the
# probe writes one console line of its own, which must be seen, so that a browser that
# reports no console lines at all cannot pass.
#
#   bash scripts/browser-test.sh [path/to/anisofit]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/anisofit}"
bin="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"
browser="$(command -v chromium-headless-shell || command -v chromium || true)"
if [ -z "$browser" ]; then
  echo "browser-test: no chromium-headless-shell or chromium (scripts/install-deps.sh)" >&2
  exit 1
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$work" && "$bin" demo --folds 2 > /dev/null 2> demo.log)
report="$work/anisofit-demo"

if grep -Eio '(src|href)="(https?:)?//[^"]*' "$report/report.html" | head -1 | grep -q .; then
  echo "browser-test: the page names a network resource:" >&2
  grep -Eio '(src|href)="(https?:)?//[^"]*' "$report/report.html" | head -3 >&2
  exit 1
fi

status=0
for size in 400x800 1400x900; do
  width=${size%x*}
  height=${size#*x}
  cat > "$report/probe.html" <<PROBE
<!DOCTYPE html><html><body style="margin:0">
<iframe id="f" src="report.html" style="width:${width}px;height:${height}px;border:0"></iframe>
<pre id="out">not loaded</pre>
<script>
document.getElementById('f').addEventListener('load', () => {
  const d = document.getElementById('f').contentDocument;
  const fails = [];
  const html = d.documentElement;
  if (html.scrollWidth > html.clientWidth)
    fails.push('scrolls sideways: ' + html.scrollWidth + ' px of content in ' + html.clientWidth);
  const parts = [...d.querySelectorAll('figure svg.chart, figure img')];
  if (parts.length < 10) fails.push('only ' + parts.length + ' figure parts');
  parts.forEach((e, i) => {
    const b = e.getBoundingClientRect();
    if (!(b.width > 0 && b.height > 0)) fails.push('figure part ' + i + ' has size ' + b.width + 'x' + b.height);
    if (b.right > html.clientWidth + 1) fails.push('figure part ' + i + ' ends at ' + b.right);
  });
  const v = d.getElementById('verdict');
  if (!v) fails.push('no verdict');
  else if (v.getBoundingClientRect().top >= ${height} || v.getBoundingClientRect().height <= 0)
    fails.push('verdict not above the fold (top ' + v.getBoundingClientRect().top + ')');
  console.log('probe: measured');
  document.getElementById('out').textContent = fails.length ? 'FAIL ' + fails.join('; ') : 'PASS';
});
</script></body></html>
PROBE
  "$browser" --no-sandbox --disable-gpu --headless --allow-file-access-from-files \
    --enable-logging=stderr --v=0 --virtual-time-budget=20000 --window-size=$((width + 20)),$((height + 100)) \
    --dump-dom "file://$report/probe.html" > "$work/dom-$width.html" 2> "$work/log-$width.txt" || true
  verdict="$(grep -o '<pre id="out">[^<]*' "$work/dom-$width.html" | sed 's/<pre id="out">//')"
  if ! grep -q 'CONSOLE.*"probe: measured"' "$work/log-$width.txt"; then
    echo "browser-test: $width px: the browser reported no console line of the probe" >&2
    status=1
  fi
  if grep 'CONSOLE' "$work/log-$width.txt" | grep -q 'report.html'; then
    echo "browser-test: $width px: the page wrote to the console:" >&2
    grep 'CONSOLE' "$work/log-$width.txt" | grep 'report.html' | head -5 >&2
    status=1
  fi
  if [ "$verdict" != "PASS" ]; then
    echo "browser-test: $width px: ${verdict:-no result}" >&2
    status=1
  else
    echo "browser-test: $width px: no console message, no sideways scroll, every figure laid out, verdict above the fold" >&2
  fi
done
exit $status
