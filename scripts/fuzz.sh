#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ in the sanitizer build, build-asan/ (clang,
# AddressSanitizer and UndefinedBehaviorSanitizer, scripts/build-env.sh: the objects that
# `scripts/test.sh --sanitize` built serve here too, so after it only the targets are linked)
# and runs each on its seed corpus for a bounded time. Any crash, sanitizer report or leak
# fails the script (libFuzzer exits non-zero and leaves the input as crash-*/leak-* in
# build-asan/findings/). docs/fuzzing.md says more.
# Usage: bash scripts/fuzz.sh [SECONDS_IN_ALL] [TARGET...]
#   SECONDS_IN_ALL  time shared by the targets (default 60)
#   TARGET          e.g. csv_fuzz (default: every fuzz/*_fuzz.cc)
set -euo pipefail
cd "$(dirname "$0")/.."
total="${1:-60}"
shift || true
targets=("$@")
if [ "${#targets[@]}" -eq 0 ]; then
  for f in fuzz/*_fuzz.cc; do targets+=("$(basename "$f" .cc)"); done
fi
source scripts/build-env.sh
build=$ANISOFIT_SANITIZED_DIR
if [ ! -f "$build/CMakeCache.txt" ] || ! grep -q '^ANISOFIT_FUZZ:BOOL=ON' "$build/CMakeCache.txt"; then
  configure_sanitized
fi
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"
each=$(( total / ${#targets[@]} ))
[ "$each" -ge 1 ] || each=1
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p "$build/findings"
for t in "${targets[@]}"; do
  seeds="fuzz/corpus/${t%_fuzz}"
  work="$build/corpus/${t%_fuzz}"  # new inputs go here, never into the committed seeds
  mkdir -p "$work"
  echo "fuzz: $t for ${each} s (seeds in $seeds)" >&2
  "$build/$t" -max_total_time="$each" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$build/findings/" -print_final_stats=1 "$work" "$seeds"
done
