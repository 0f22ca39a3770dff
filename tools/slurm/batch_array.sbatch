#!/bin/bash
# One shard of a viaface batch per Slurm array task; merge the shards' manifests afterwards.
#   jobid=$(sbatch --parsable --array=0-7 tools/slurm/batch_array.sbatch plan.csv stimuli [batch options])
#   sbatch --dependency=afterany:$jobid --wrap "viaface batch merge stimuli"
# Every task writes into the same folder (each item's files and record are its own, and each
# shard has its own manifest), so the folder must be on storage all nodes see.
#SBATCH --job-name=viaface-batch
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --output=viaface-batch-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-N tools/slurm/batch_array.sbatch PLAN OUT_DIR [batch options]" >&2
  exit 2
fi
plan="$1"
out="$2"
shift 2
: "${SLURM_ARRAY_TASK_ID:?not a Slurm array task (submit with sbatch --array=0-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task (submit with sbatch --array=0-N)}"
exec "${VIAFACE:-viaface}" --quiet batch "$plan" -o "$out" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" "$@"
