#!/usr/bin/env bash
# Fails when a C++ file of the repository differs from the project's .clang-format style.
# Usage: bash scripts/check-format.sh        (fix with: git ls-files '*.cc' '*.h' | xargs clang-format -i)
set -euo pipefail
cd "$(dirname "$0")/.."
git ls-files -z '*.cc' '*.h' | xargs -0 clang-format --dry-run -Werror
echo "check-format: every C++ file follows .clang-format" >&2
