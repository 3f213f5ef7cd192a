#!/usr/bin/env bash
# Keeps the reference sweep's new runs in the repository: data/reference-new-runs.h5 gets every record in the
# sweep folder plus the rows it already holds (whose records may be gone), so that a fresh clone takes them as
# done (data/reference-sweep.toml's `known`, docs/calibration.md "Known runs").
#
#   scripts/save_new_runs.sh [SWEEP_DIR] [VIBRHEO]
#
# SWEEP_DIR defaults to sweeps/reference, VIBRHEO to build/app/vibrheo. The runs of data/reference-dataset.h5 are
# not copied (they are known from there). Written atomically (vibrheo dataset build), from the repository's root so
# that the rows' origins are relative paths.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
sweep=$(realpath -m "${1:-$root/sweeps/reference}")
vibrheo=$(realpath -m "${2:-$root/build/app/vibrheo}")
[ -x "$vibrheo" ] || { echo "error: $vibrheo is not an executable" >&2; exit 2; }
[ -d "$sweep/runs" ] || { echo "error: $sweep is not a sweep folder (no runs/)" >&2; exit 2; }
stage=$(mktemp -d "$root/data/.new-runs-stage.XXXXXX")
trap 'rm -rf "$stage"' EXIT
# The reference design with only the new-runs dataset known (relative to the stage folder, inside data/): its rows
# are merged, the records added. Paths relative to the root keep the origins free of this machine's folders.
if [ -f "$root/data/reference-new-runs.h5" ]; then
  sed 's|^known = .*$|known = "../reference-new-runs.h5"|' "$root/data/reference-sweep.toml" > "$stage/design.toml"
else
  grep -v '^known = ' "$root/data/reference-sweep.toml" > "$stage/design.toml"
fi
rel_sweep=$(realpath -m --relative-to="$root" "$sweep")
rel_stage=$(realpath -m --relative-to="$root" "$stage")
(cd "$root" && "$vibrheo" dataset build "$rel_sweep" --config "$rel_stage/design.toml" --out "$rel_stage/new-runs.h5" \
  --series-points 200)
mv -f "$stage/new-runs.h5" "$root/data/reference-new-runs.h5"
echo "saved: data/reference-new-runs.h5"
