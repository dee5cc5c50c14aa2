#!/bin/bash
# A model library converted by a Slurm array job: every task runs `quadparam batch` on the same
# inputs with --shard TASK/COUNT, so the tasks split the library by its stable (sorted) order with no
# coordination; every task writes into the same OUTROOT (a shared file system), each its own
# batch-I-of-N.jsonl and summary-I-of-N.csv. --resume makes a requeued or rerun task skip the
# models that are complete. The arguments are batch's: INPUTS... -o OUTROOT [options].
#
#   sbatch --array=0-9 tools/slurm/quadparam_batch.sbatch /data/scans -o /data/assets --levels 4
#   cat /data/assets/batch-*-of-10.jsonl     # one status line per model
#
# QUADPARAM names the executable (default: quadparam on PATH). Each task converts
# --cpus-per-task models at once, one thread each (outputs are the same bytes at any thread count).
#SBATCH --job-name=quadparam-batch
#SBATCH --array=0-2
#SBATCH --cpus-per-task=1
#SBATCH --output=quadparam-batch-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?run this script with sbatch --array}"
count="${SLURM_ARRAY_TASK_COUNT:-$(( ${SLURM_ARRAY_TASK_MAX:-0} - ${SLURM_ARRAY_TASK_MIN:-0} + 1 ))}"
index=$(( SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0} ))
exec "${QUADPARAM:-quadparam}" batch "$@" --shard "$index/$count" --jobs "${SLURM_CPUS_PER_TASK:-1}" --threads 1 \
  --resume
