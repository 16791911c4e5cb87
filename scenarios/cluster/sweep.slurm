#!/bin/bash
# A plantbench sweep as a Slurm job array: task K of N runs shard K/N of the cases, all tasks
# write into one shared folder, and a preempted task resubmitted with --resume only runs the
# cases it had not finished. Submit from the repository root:
#   SCENARIO=scenarios/tendon3_aprbs.toml OUT=/shared/sweeps sbatch --array=0-7 scenarios/cluster/sweep.slurm
# then merge the tables once every task is done (a dependent job, or by hand):
#   plantbench sweep "$SCENARIO" --out "$OUT" --merge-only
#SBATCH --job-name=plantbench-sweep
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --requeue
set -euo pipefail
: "${SCENARIO:?set SCENARIO to a scenario file}"
: "${OUT:?set OUT to a folder every node can write}"
plantbench sweep "$SCENARIO" --out "$OUT" --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --jobs 1 --resume
