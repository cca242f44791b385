#!/usr/bin/env bash
# The demo report in a real browser (Debian's chromium-headless-shell, or chromium): loads
# report.html headless at a phone's width (400 px) and a laptop's (1400 px) and fails unless
#   - no console message comes from the page (errors, refused loads: the page's
#     Content-Security-Policy forbids every request, so any attempt to reach the network is
#     refused and reported on the console), and the page names no http(s) resource;
#   - the page does not scroll sideways (document width <= viewport width);
#   - every figure's charts and renders are laid out with a non-zero size;
#   - the verdict box lies within the first screen (above the fold);
#   - no text of a chart is drawn smaller than 9 px (its font size times the chart's scale on
#     the screen), at 400 px as at 1400.
# A probe page beside the report loads it in an iframe of each size and measures it; the
# probe writes one console line of its own, which must be seen, so that a browser that
# reports no console lines at all cannot pass.
# Then the same checks on the reports of two synthetic files of 20,000 and 200,000 samples,
# whose charts are binned (report/density.h), and fails unless
#   - each page is under 3 MB, and the larger file's page is within 5 % of the smaller's
#     (the page's size does not grow with the number of samples);
#   - Chromium loads and lays out the larger page in under 5 s, and in under 4 times the
#     smaller page's time (each the fastest of two loads).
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
# check_layout DIR NAME: the layout checks on DIR/report.html at 400 and 1400 px.
check_layout() {
  local report=$1 name=$2 size width height verdict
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
  const w = document.getElementById('f').contentWindow;
  const fails = [];
  const html = d.documentElement;
  if (html.scrollWidth > html.clientWidth)
    fails.push('scrolls sideways: ' + html.scrollWidth + ' px of content in ' + html.clientWidth);
  const shown = (e) => w.getComputedStyle(e).display !== 'none';
  const parts = [...d.querySelectorAll('figure svg.chart, figure img')].filter(shown);
  if (parts.length < 10) fails.push('only ' + parts.length + ' figure parts');
  parts.forEach((e, i) => {
    const b = e.getBoundingClientRect();
    if (!(b.width > 0 && b.height > 0)) fails.push('figure part ' + i + ' has size ' + b.width + 'x' + b.height);
    if (b.right > html.clientWidth + 1) fails.push('figure part ' + i + ' ends at ' + b.right);
  });
  // Each text of a shown chart: its font size in the chart's units times the chart's scale.
  let smallest = Infinity, where = '';
  parts.filter((e) => e.tagName === 'svg').forEach((svg) => {
    svg.querySelectorAll('text').forEach((t) => {
      const m = t.getScreenCTM();
      if (!m) return;
      const px = parseFloat(w.getComputedStyle(t).fontSize) * Math.hypot(m.a, m.b);
      if (px < smallest) smallest = px, where = (svg.closest('figure') || {}).id + ': "' + t.textContent + '"';
    });
  });
  if (!(smallest >= 9)) fails.push('chart text at ' + smallest.toFixed(1) + ' px (' + where + ')');
  const v = d.getElementById('verdict');
  if (!v) fails.push('no verdict');
  else if (v.getBoundingClientRect().top >= ${height} || v.getBoundingClientRect().height <= 0)
    fails.push('verdict not above the fold (top ' + v.getBoundingClientRect().top + ')');
  console.log('probe: measured');
  document.getElementById('out').textContent = fails.length ? 'FAIL ' + fails.join('; ')
      : 'PASS smallest chart text ' + smallest.toFixed(1) + ' px (' + where + ')';
});
</script></body></html>
PROBE
    "$browser" --no-sandbox --disable-gpu --headless --allow-file-access-from-files \
      --enable-logging=stderr --v=0 --virtual-time-budget=20000 --window-size=$((width + 20)),$((height + 100)) \
      --dump-dom "file://$report/probe.html" > "$work/dom-$width.html" 2> "$work/log-$width.txt" || true
    verdict="$(grep -o '<pre id="out">[^<]*' "$work/dom-$width.html" | sed 's/<pre id="out">//')"
    if ! grep -q 'CONSOLE.*"probe: measured"' "$work/log-$width.txt"; then
      echo "browser-test: $name, $width px: the browser reported no console line of the probe" >&2
      status=1
    fi
    if grep 'CONSOLE' "$work/log-$width.txt" | grep -q 'report.html'; then
      echo "browser-test: $name, $width px: the page wrote to the console:" >&2
      grep 'CONSOLE' "$work/log-$width.txt" | grep 'report.html' | head -5 >&2
      status=1
    fi
    if [ "${verdict%% *}" != "PASS" ]; then
      echo "browser-test: $name, $width px: ${verdict:-no result}" >&2
      status=1
    else
      echo "browser-test: $name, $width px: no console message, no sideways scroll, every figure laid out, verdict above the fold, ${verdict#PASS }" >&2
    fi
  done
}

# layout_ms DIR: the milliseconds from the probe's start to the report laid out in its iframe
# (1400 px wide), the fastest of two loads; real time, so no virtual time budget.
layout_ms() {
  local report=$1 run best=
  cat > "$report/timing.html" <<'PROBE'
<!DOCTYPE html><html><body style="margin:0"><script>const t0 = performance.now();</script>
<iframe id="f" src="report.html" style="width:1400px;height:900px;border:0"></iframe>
<pre id="out">not loaded</pre>
<script>
document.getElementById('f').addEventListener('load', () => {
  const d = document.getElementById('f').contentDocument;
  d.querySelectorAll('svg, img').forEach((e) => e.getBoundingClientRect());
  document.getElementById('out').textContent = 'ms ' + Math.round(performance.now() - t0);
});
</script></body></html>
PROBE
  for run in 1 2; do
    local ms
    ms="$("$browser" --no-sandbox --disable-gpu --headless --allow-file-access-from-files \
      --window-size=1420,1000 --dump-dom "file://$report/timing.html" 2> /dev/null |
      grep -o '<pre id="out">ms [0-9]*' | sed 's/.*ms //' || true)"
    if [ -z "$ms" ]; then
      echo "browser-test: $report: the timing probe gave no result" >&2
      echo 999999
      return
    fi
    if [ -z "$best" ] || [ "$ms" -lt "$best" ]; then best=$ms; fi
  done
  echo "$best"
}

check_layout "$report" "the demo"

# Reports of many samples: binned charts, a page whose size does not grow with the file.
for n in 20000 200000; do
  "$bin" synth --model takagi --param a=0.05 --param b=0.2 --design random --count $n \
    --noise-rel 0.01 --seed 1 --out "$work/s$n.csv" > /dev/null
  "$bin" compare "$work/s$n.csv" --out "$work/r$n" --folds 0 --quiet > /dev/null
  check_layout "$work/r$n" "$n samples"
done
small=$(stat -c %s "$work/r20000/report.html")
large=$(stat -c %s "$work/r200000/report.html")
echo "browser-test: report.html of 20000 samples $small bytes, of 200000 samples $large bytes" >&2
for bytes in $small $large; do
  if [ "$bytes" -ge 3000000 ]; then
    echo "browser-test: a page of $bytes bytes, 3 MB or more" >&2
    status=1
  fi
done
if [ $((100 * (large > small ? large - small : small - large))) -gt $((5 * small)) ]; then
  echo "browser-test: the page grows with the samples: $small bytes for 20000, $large for 200000" >&2
  status=1
fi
t_small=$(layout_ms "$work/r20000")
t_large=$(layout_ms "$work/r200000")
echo "browser-test: laid out in $t_small ms (20000 samples) and $t_large ms (200000 samples)" >&2
if [ "$t_large" -ge 5000 ]; then
  echo "browser-test: the page of 200000 samples took $t_large ms to lay out, 5 s or more" >&2
  status=1
fi
if [ "$t_large" -gt $((4 * t_small)) ]; then
  echo "browser-test: the page of 200000 samples took over 4 times as long as that of 20000" >&2
  status=1
fi
exit $status
