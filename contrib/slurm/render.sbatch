#!/usr/bin/env bash
# One shard of an Ember render per array task.
#
#   sbatch --array=0-$((N-1)) contrib/slurm/render.sbatch SCENE.xml OUTDIR SPP [ember render options...]
#
# Task K renders sample range K of N (`--shard K/N`) of every pixel into OUTDIR/part-K/.
# Then merge with contrib/slurm/merge.sbatch (contrib/slurm/submit.sh does both, the
# merge depending on the array). EMBER names the binary (default: ember on PATH).
#SBATCH --job-name=ember-shard
#SBATCH --ntasks=1
#SBATCH --output=ember-shard-%A_%a.out
set -euo pipefail
scene=$1 out=$2 spp=$3
shift 3
k=${SLURM_ARRAY_TASK_ID:?run as an array job (sbatch --array=0-N)}
n=${SLURM_ARRAY_TASK_COUNT:?run as an array job (sbatch --array=0-N)}
# With --cpus-per-task, use that many threads (else pass --threads yourself or get all cores).
threads=()
if [ -n "${SLURM_CPUS_PER_TASK:-}" ]; then threads=(--threads "$SLURM_CPUS_PER_TASK"); fi
exec "${EMBER:-ember}" render "$scene" --spp "$spp" --shard "$k/$n" \
    "${threads[@]}" --out "$out/part-$k" "$@"
