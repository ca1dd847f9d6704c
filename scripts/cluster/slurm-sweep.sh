#!/bin/bash
# One shard of a GazeRace sweep per Slurm array task: task i of an array of N runs
# `gazerace bench --sweep SWEEP --shard i/N`. Submit with submit-slurm.sh (which also queues
# the merge), or by hand:
#
#   sbatch --array=1-8 scripts/cluster/slurm-sweep.sh
#
# Environment (all optional): SWEEP (default sweeps/targets.ron), OUT (folder for the parts,
# default sweep-parts), GAZERACE (the binary, default target/release/gazerace). Run from the
# repository root (or a copy holding the binary, tracks/ and sweeps/).
#SBATCH --job-name=gazerace-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=sweep-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=1-N $0}"
SWEEP=${SWEEP:-sweeps/targets.ron}
OUT=${OUT:-sweep-parts}
GAZERACE=${GAZERACE:-target/release/gazerace}
# Shards are 1-based and contiguous for a plain range (--array=A-B, any A); stepped or listed
# arrays would leave gaps, so they are refused.
if [ "${SLURM_ARRAY_TASK_STEP:-1}" != 1 ]; then
    echo "slurm-sweep.sh: submit a plain range (--array=1-N), not a stepped or listed one" >&2
    exit 2
fi
FIRST=${SLURM_ARRAY_TASK_MIN:-1}
N=${SLURM_ARRAY_TASK_COUNT:-$(( ${SLURM_ARRAY_TASK_MAX:-1} - FIRST + 1 ))}
K=$(( SLURM_ARRAY_TASK_ID - FIRST + 1 ))
mkdir -p "$OUT"
exec "$GAZERACE" bench --sweep "$SWEEP" --shard "$K/$N" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --json "$OUT/part-$K-of-$N.json"
