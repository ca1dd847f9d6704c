#!/bin/bash
# Submits a sweep as a Slurm job array of N shards and, after all of them succeed, one job
# that merges their parts into OUT_JSON (the same document an unsharded run writes).
#
#   scripts/cluster/submit-slurm.sh [N] [SWEEP] [OUT_JSON]
#   scripts/cluster/submit-slurm.sh 8 sweeps/targets.ron sweep.json
set -euo pipefail
N=${1:-8}
export SWEEP=${2:-sweeps/targets.ron}
MERGED=${3:-sweep.json}
export OUT=${OUT:-sweep-parts}
export GAZERACE=${GAZERACE:-target/release/gazerace}
here=$(dirname "$0")
array=$(sbatch --parsable --export=ALL --array="1-$N" "$here/slurm-sweep.sh")
array=${array%%;*}   # --parsable prints "id" or "id;cluster"
parts=$(for k in $(seq 1 "$N"); do printf '%q ' "$OUT/part-$k-of-$N.json"; done)
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" \
    --job-name=gazerace-merge --output=sweep-merge-%j.out \
    --wrap="$(printf '%q ' "$GAZERACE" bench merge "$MERGED") $parts")
merge=${merge%%;*}
echo "array job $array ($N shards), merge job $merge -> $MERGED"
