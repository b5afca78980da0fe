#!/usr/bin/env bash
# Merges the shards rendered by render.sbatch into OUTDIR/IMAGE (bit-identical to
# one uninterrupted render). Submit it depending on the array job:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID contrib/slurm/merge.sbatch OUTDIR IMAGE
#SBATCH --job-name=ember-merge
#SBATCH --ntasks=1
#SBATCH --output=ember-merge-%j.out
set -euo pipefail
out=$1 image=$2
shopt -s nullglob
parts=("$out"/part-*/"$image")
if [ ${#parts[@]} -eq 0 ]; then
    echo "merge.sbatch: no parts $out/part-*/$image" >&2
    exit 1
fi
exec "${EMBER:-ember}" merge "${parts[@]}" -o "$out/$image"
