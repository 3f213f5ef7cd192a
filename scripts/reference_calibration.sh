#!/usr/bin/env bash
# The reference calibration from its sweep folder: the dataset, the fitted law, the figures and the comparison
# with the paper, each written where the repository keeps it. The exact commands that regenerate data/:
#
#   vibrheo sweep --config data/reference-sweep.toml --out sweeps/reference --workers 2 --design-order
#   scripts/reference_calibration.sh [SWEEP_DIR] [VIBRHEO]
#
# SWEEP_DIR defaults to sweeps/reference, VIBRHEO to build/app/vibrheo. Writes
#   data/reference-dataset.h5    vibrheo dataset build SWEEP_DIR (summaries + 200-point series per run)
#   data/reference-law.json      vibrheo fit (the calibrated law file, with intervals, hash and envelope)
#   data/reference-fit.json      vibrheo fit --json (every stage, for the figures and the table)
#   docs/figures/calibration-*.png   scripts/plot_calibration.py (the paper's figures from the dataset)
#   docs/calibration.md          the table between its "comparison" markers, by scripts/compare_with_paper.py
# Each output is written atomically by the tool that makes it; a failing step stops the script (exit != 0).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
sweep=${1:-$root/sweeps/reference}
vibrheo=${2:-$root/build/app/vibrheo}
python=${VIBRHEO_PYTHON:-/usr/bin/python3}
[ -x "$vibrheo" ] || { echo "error: $vibrheo is not an executable (build the vibrheo target, or pass VIBRHEO)" >&2; exit 2; }
[ -d "$sweep/runs" ] || { echo "error: $sweep is not a sweep folder (no runs/)" >&2; exit 2; }

"$vibrheo" sweep --config "$root/data/reference-sweep.toml" --dry-run --out "$sweep" | tail -1
"$vibrheo" dataset build "$sweep" --out "$root/data/reference-dataset.h5" --series-points 200
fit_tmp="$root/data/reference-fit.json.tmp.$$"
trap 'rm -f "$fit_tmp"' EXIT
"$vibrheo" fit "$root/data/reference-dataset.h5" --out "$root/data/reference-law.json" --json --bootstrap 200 --seed 1 > "$fit_tmp"
mv "$fit_tmp" "$root/data/reference-fit.json"
"$python" "$root/scripts/plot_calibration.py" "$root/data/reference-dataset.h5" --fit "$root/data/reference-fit.json" \
  --out-dir "$root/docs/figures" --prefix calibration-
"$python" "$root/scripts/compare_with_paper.py" "$root/data/reference-fit.json" --dataset "$root/data/reference-dataset.h5" \
  --out "$root/data/reference-comparison.md"
# The table into docs/calibration.md, between its markers (one source: this generated file).
"$python" - "$root/docs/calibration.md" "$root/data/reference-comparison.md" <<'EOF'
import os, sys
doc, table = sys.argv[1], open(sys.argv[2]).read()
text = open(doc).read()
begin, end = "<!-- comparison:begin (scripts/reference_calibration.sh) -->", "<!-- comparison:end -->"
if begin not in text or end not in text:
    sys.exit(f"error: {doc} lacks the comparison markers")
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
tmp = f"{doc}.tmp.{os.getpid()}"
open(tmp, "w").write(head + begin + "\n" + table + end + tail)
os.replace(tmp, doc)
EOF
echo "reference calibration: data/reference-{dataset.h5,law.json,fit.json,comparison.md}, docs/figures/calibration-*.png"
