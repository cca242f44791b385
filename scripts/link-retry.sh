#!/usr/bin/env bash
# The linker launcher of the build trees (scripts/build-env.sh): runs the link command given,
# and when it has not finished in 300 s, stops it and runs it once more. Debian 12's mold has
# been seen to spin forever on a link that the same command, run again, finishes at once
# (twice, on test binaries of this project); a link here takes seconds.
set -uo pipefail
for attempt in 1 2; do
  timeout --kill-after=10 300 "$@"
  status=$?
  if [ "$status" -ne 124 ] && [ "$status" -ne 137 ]; then exit "$status"; fi
  echo "link-retry: the link did not finish in 300 s (attempt $attempt): $*" | cut -c1-300 >&2
done
exit 124
