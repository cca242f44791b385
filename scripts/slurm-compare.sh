#!/usr/bin/env bash
# One material per task of a Slurm job array, then the index page merged after.
#
#   n=$(grep -cv '^\s*\(#\|$\)' materials.list)
#   job=$(sbatch --parsable --array=0-$((n - 1)) scripts/slurm-compare.sh materials.list out/)
#   sbatch --dependency=afterany:$job --wrap "anisofit compare materials.list --out out/ --merge"
#
# Task i compares the materials i, i + N, i + 2N, ... of the list (N = the array's task count;
# with --array=0-(n-1) that is one material each) into out/<name>/. Materials whose report is
# complete and current are skipped, so a resubmitted array redoes only what failed or changed.
# The merge (`--merge`) compares nothing: it writes out/index.html, out/summary.csv and
# out/summary.json from the reports, naming the materials that have none. docs/batch.md describes the whole procedure.
# Extra arguments after LIST and OUT go to `anisofit compare` (e.g. --folds 0 --subsample 4).
#SBATCH --job-name=anisofit-compare
#SBATCH --cpus-per-task=4
#SBATCH --output=anisofit-compare-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 MATERIALS.list OUT_DIR [compare options...]" >&2
  exit 2
fi
list=$1 out=$2
shift 2
: "${SLURM_ARRAY_TASK_ID:?run under sbatch --array (or set SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT)}"
: "${SLURM_ARRAY_TASK_COUNT:?run under sbatch --array}"
# Arrays need not start at 0 (--array=1-10): the task's index counts from the first.
index=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
anisofit=${ANISOFIT:-anisofit}
exec "$anisofit" compare "$list" --out "$out" --threads "${SLURM_CPUS_PER_TASK:-0}" \
  --task-index "$index" --task-count "$SLURM_ARRAY_TASK_COUNT" "$@"
