#!/bin/bash
# A study as a Slurm job array: every array task runs one shard of the study's jobs, and a last
# job merges the shards into the same study.json and report.md as an unsharded run.
#
#   sbatch --array=1-8 docs/examples/slurm_study.sh STUDY.json OUT
#   sbatch --dependency=afterok:<array job id> --wrap "aqwa-harness study-merge OUT/shards/* --out OUT"
#
# Slurm sets SLURM_ARRAY_TASK_ID (1..N with --array=1-N) and SLURM_ARRAY_TASK_COUNT (N).
# AQWA_HARNESS names the aqwa-harness program (default: the one on PATH).
#SBATCH --job-name=fuzzymoor-study
#SBATCH --cpus-per-task=1
set -euo pipefail
study=${1:?usage: slurm_study.sh STUDY.json OUT}
out=${2:?usage: slurm_study.sh STUDY.json OUT}
task=${SLURM_ARRAY_TASK_ID:?not inside a Slurm array job (SLURM_ARRAY_TASK_ID unset)}
count=${SLURM_ARRAY_TASK_COUNT:?not inside a Slurm array job (SLURM_ARRAY_TASK_COUNT unset)}
# The array must be 1..N: --shard takes a 1-based index.
if [ "$task" -lt 1 ] || [ "$task" -gt "$count" ]; then
  echo "slurm_study.sh: array index $task outside 1..$count (submit with --array=1-$count)" >&2
  exit 2
fi
exec "${AQWA_HARNESS:-aqwa-harness}" study "$study" --jobs 1 --shard "$task/$count" \
  --out "$out/shards/$task"
