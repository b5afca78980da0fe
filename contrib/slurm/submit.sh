#!/usr/bin/env bash
# Submits an N-shard Ember render as a Slurm array job plus a merge job that
# depends on it, and (with --wait) waits for the merge.
#
#   contrib/slurm/submit.sh [--wait] SCENE.xml OUTDIR IMAGE SPP N [ember render options...]
#
# IMAGE is the camera's ImageName (render one camera: pass --camera ID if the scene has several).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
wait=()
if [ "${1:-}" = --wait ]; then wait=(--wait); shift; fi
scene=$1 out=$2 image=$3 spp=$4 n=$5
shift 5
mkdir -p "$out"
array=$(sbatch --parsable --array="0-$((n - 1))" --chdir="$out" \
    "$here/render.sbatch" "$scene" "$out" "$spp" "$@")
array=${array%%;*}
echo "submitted shards: job $array"
merge=$(sbatch --parsable "${wait[@]}" --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --chdir="$out" "$here/merge.sbatch" "$out" "$image")
echo "merge: job ${merge%%;*}"
# sbatch --wait also returns 0 when a failed shard got the merge cancelled: check the result.
if [ ${#wait[@]} -gt 0 ] && ! grep -qs '^merged ' "$out/ember-merge-${merge%%;*}.out"; then
    echo "submit.sh: the merge did not run: a shard or the merge failed (see $out/ember-*.out)" >&2
    exit 1
fi
