#!/bin/bash
# A sweep as a Slurm array job, one point per task (docs/cluster.md):
#   esail-bench sweep S.toml --set KEY=V1,V2 --out "$DIR" --plan-only     # prints N points
#   sbatch --array=0-$((N - 1)) --export=ALL,SWEEP_DIR="$DIR" deploy/slurm/sweep.sbatch
#   esail-bench sweep --collect "$DIR"
# DIR must be on a file system every node sees. A point that fails its assertions exits 1 and
# its task shows FAILED; --collect gathers whatever finished and lists the missing points.
#SBATCH --job-name=esail-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%A_%a.log
set -euo pipefail
: "${SWEEP_DIR:?set SWEEP_DIR to the directory of the sweep plan}"
ESAIL_BENCH=${ESAIL_BENCH:-esail-bench}
# --point with no index reads $SLURM_ARRAY_TASK_ID.
exec "$ESAIL_BENCH" sweep "$SWEEP_DIR" --point
