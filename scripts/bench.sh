#!/usr/bin/env bash
# The speed-against-accuracy benchmark and docs/performance.md, regenerated in one command.
# Builds the benchmarks (Release, warnings as errors) in build-bench/, then on one machine,
# one after another:
#   1. writes the 10^6-sample file every external contender fits (fit_bench --write-data) and
#      fits it with numpy + scipy least_squares (bench/scipy_fit.py);
#   2. runs every method of bench/fit_bench.cc at 10^3 ... 10^6 samples, interleaved, with the
#      scipy results added: docs/figures/speed_accuracy.csv and .svg, and the tables;
#   3. times the default fit at 10^6 and 10^7 samples in processes of their own, with the
#      memory the fitter holds a sample;
#   4. times `anisofit compare` on 10^5 samples (every candidate, 5 folds, report) and the CSV
#      reader on 10^7 rows (bench/csv_load.cc);
#   5. times the whole command (start, read the CSV, fit, write JSON) of anisofit, the textbook
#      Ceres program (bench/textbook_fit.cc) and pandas + scipy at 10^4 ... 10^7 samples, each
#      in a process of its own, interleaved (3 repeats, 1 at 10^7), beside anisofit's fit alone
#      (bench/whole_command.cc): docs/figures/whole_command.csv and .svg, and the table;
#   6. times `anisofit compare --jobs 2` of a batch of 20 UTIA materials (bench/batch_bench.py);
# and writes docs/performance.md from bench/performance.md.in with the results.
# Usage: bash scripts/bench.sh [extra fit_bench arguments, e.g. --repeats 5]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DANISOFIT_WERROR=ON \
  -DANISOFIT_BUILD_TESTS=OFF -DANISOFIT_PYTHON=OFF "${launcher[@]}" > /dev/null
cmake --build build-bench -j"$(nproc)" --target fit_bench csv_load anisofit textbook_fit \
  whole_command
python=/usr/bin/python3  # Debian's, with Debian's numpy and scipy
[ -x "$python" ] || python=python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
bench=build-bench/fit_bench

echo "bench: the 10^6-sample file and the scipy fits..." >&2
"$bench" --sizes 1000000 --write-data "$work/samples.csv"
"$python" bench/scipy_fit.py "$work/samples.csv" --repeats 3 > "$work/scipy.json"

echo "bench: every method at 10^3 ... 10^6 samples..." >&2
"$bench" --sizes 1000,10000,100000,1000000 --repeats 3 --external "$work/scipy.json" \
  --csv docs/figures/speed_accuracy.csv --chart docs/figures/speed_accuracy.svg \
  --markdown "$work/measured.md" --profile "$@" > /dev/null

echo "bench: the default fit alone, 10^6 and 10^7 samples..." >&2
"$bench" --sizes 1000000 --memory --markdown "$work/memory6.md" > /dev/null
"$bench" --sizes 10000000 --memory --markdown "$work/memory7.md" > /dev/null

echo "bench: compare of 10^5 samples, CSV reading of 10^7 rows..." >&2
build-bench/anisofit synth --model takagi --param a=0.08 --param b=0.3 --param c=1 \
  --param ks=1 --param kd=0.2 --design random --count 95000 --grazing 5000 --noise-rel 0.01 \
  --seed 1 --out "$work/compare.csv" > /dev/null
start=$(date +%s.%N)
build-bench/anisofit compare "$work/compare.csv" --out "$work/report" --quiet > /dev/null
end=$(date +%s.%N)
compare_s=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }')
build-bench/csv_load 10000000 > "$work/csv.txt" 2>&1

echo "bench: the whole command at 10^4 ... 10^7 samples..." >&2
# One run at 10^7 samples: there the textbook program alone takes a minute or more.
build-bench/whole_command --work "$work/whole" --repeats 3 --largest-repeats 1 \
  --python "$python" --csv docs/figures/whole_command.csv --chart docs/figures/whole_command.svg \
  --markdown "$work/whole.md" > /dev/null

echo "bench: a batch of 20 UTIA materials..." >&2
"$python" bench/batch_bench.py build-bench/anisofit "$work/batch" --materials 20 --jobs 2 \
  --markdown "$work/batch.md"

{
  echo "Default fit, each in a process of its own:"
  echo
  echo "- $(cat "$work/memory6.md")"
  echo "- $(cat "$work/memory7.md")"
  echo
  echo "\`anisofit compare\` of 10^5 samples (6 candidates, 5 folds, the report with its renders): ${compare_s} s wall."
  echo
  echo "CSV reading of 10^7 rows (\`build-bench/csv_load 10000000\`):"
  echo
  echo '```'
  cat "$work/csv.txt"
  echo '```'
} > "$work/others.md"

"$python" - "$work" <<'PY'
import pathlib, sys
work = pathlib.Path(sys.argv[1])
page = pathlib.Path("bench/performance.md.in").read_text()
page = page.replace("{{MEASURED}}", (work / "measured.md").read_text().rstrip())
page = page.replace("{{OTHERS}}", (work / "others.md").read_text().rstrip())
page = page.replace("{{WHOLE}}", (work / "whole.md").read_text().rstrip())
page = page.replace("{{BATCH}}", (work / "batch.md").read_text().rstrip())
out = pathlib.Path("docs/performance.md")
tmp = out.with_suffix(".md.tmp")
tmp.write_text(page)
tmp.replace(out)
PY
echo "bench: wrote docs/performance.md, docs/figures/speed_accuracy.svg and .csv," \
  "docs/figures/whole_command.svg and .csv" >&2
