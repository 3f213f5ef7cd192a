#!/usr/bin/env bash
# The shipped scenes' numbers and figures, regenerated with the library's current default law: every
# examples/scenarios/*.toml through `vibrheo run`, the numbers table (scripts/scene_numbers.py) put into
# docs/scenarios.md between its "scenes" markers, and the scene figures the docs show copied to docs/figures/.
#
#   scripts/shipped_scenes.sh [VIBRHEO]
#
# Run it after a recalibration (scripts/reference_calibration.sh) and a rebuild: the default law is built into
# the library, so the scenes see a new law only once vibrheo is rebuilt. VIBRHEO defaults to
# build/app/vibrheo; the Python with matplotlib is $VIBRHEO_PYTHON, else /usr/bin/python3. Everything is made
# in a temporary folder first and moved into place only when every scene ran, so a failing scene leaves the
# docs as they were. The prose of docs/scenarios.md quotes some of these numbers: read the table's diff.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
vibrheo=$(realpath -m "${1:-$root/build/app/vibrheo}")
python=${VIBRHEO_PYTHON:-/usr/bin/python3}
[ -x "$vibrheo" ] || { echo "error: $vibrheo is not an executable (build the vibrheo target, or give its path)" >&2; exit 2; }

stage=$(mktemp -d "$root/docs/.scenes-stage.XXXXXX")
trap 'rm -rf "$stage"' EXIT
args=()
# The default scene first, then the others in name order (the table's columns).
scenes=("$root/examples/scenarios/shallow-fault.toml")
for scene in "$root"/examples/scenarios/*.toml; do
  [ "$(basename "$scene")" = shallow-fault.toml ] || scenes+=("$scene")
done
for scene in "${scenes[@]}"; do
  name=$(basename "$scene" .toml)
  echo "vibrheo run examples/scenarios/$name.toml"
  # From the repository root, so that the summaries name the scenes as the docs do.
  (cd "$root" && "$vibrheo" run "examples/scenarios/$name.toml" --out "$stage/$name" \
    > "$stage/$name.log" 2>&1) || { echo "error: examples/scenarios/$name.toml failed:" >&2; tail -20 "$stage/$name.log" >&2; exit 1; }
  args+=("$name=$stage/$name")
done
"$python" "$root/scripts/scene_numbers.py" "${args[@]}" --law "$root/data/reference-law.json" --out "$stage/table.md"
"$python" "$root/scripts/splice_between_markers.py" "$root/docs/scenarios.md" "$stage/table.md" "$stage/scenarios.md" scenes
# The figures the docs show (each a rename within one file system).
figures=(shallow-fault/phase-diagram.png:readme-phase-diagram.png
         shallow-fault/phase-diagram.png:scenario-shallow-fault-phase-diagram.png
         shallow-fault/depth-profile.png:scenario-shallow-fault-depth-profile.png
         seismic-slope/slip-history.png:scenario-seismic-slope-slip.png)
for pair in "${figures[@]}"; do cp "$stage/${pair%%:*}" "$stage/${pair##*:}"; done
for pair in "${figures[@]}"; do mv -f "$stage/${pair##*:}" "$root/docs/figures/${pair##*:}"; done
mv -f "$stage/scenarios.md" "$root/docs/scenarios.md"
echo "shipped scenes: docs/scenarios.md (the table between its scenes markers), docs/figures/{readme-phase-diagram,scenario-*}.png"
