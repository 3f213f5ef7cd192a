#!/usr/bin/env bash
# The reference calibration from its sweep folder: the dataset, the fitted law, the figures and the comparison
# with the paper, each put where the repository keeps it. The exact commands that regenerate data/:
#
#   vibrheo sweep --config data/reference-sweep.toml --out sweeps/reference --workers 2 --design-order
#   scripts/reference_calibration.sh [--allow-pending] [SWEEP_DIR] [VIBRHEO]
#
# SWEEP_DIR defaults to sweeps/reference, VIBRHEO (the vibrheo executable) to build/app/vibrheo; the Python
# with matplotlib and h5py is $VIBRHEO_PYTHON, else /usr/bin/python3. A sweep with pending runs is refused
# unless --allow-pending (an intermediate calibration of what is done). Writes
#   data/reference-dataset.h5        vibrheo dataset build SWEEP_DIR --config data/reference-sweep.toml (summaries
#                                    + 200-point series per run; the runs SWEEP_DIR has no record of from the
#                                    committed dataset, data/reference-sweep.toml's `known`)
#   data/reference-law.json          vibrheo fit (the calibrated law file, with intervals, hash and envelope)
#   data/reference-fit.json          vibrheo fit --json (every stage, for the figures and the table)
#   data/reference-comparison.md     scripts/compare_with_paper.py (also copied into docs/calibration.md
#                                    between its "comparison" markers)
#   docs/figures/calibration-*.png   scripts/plot_calibration.py (the paper's figures from the dataset), and
#                                    plot_cross_validation.py, plot_law_forms.py, plot_gate_scans.py,
#                                    plot_vibrated_mu_of_I.py (from the fit's JSON)
# Everything is made in a temporary folder first and moved into place only when every step succeeded, so a
# failing step (a fit the data cannot support, say) leaves the previous outputs as they were, consistent.
set -euo pipefail
allow_pending=0
if [ "${1:-}" = --allow-pending ]; then allow_pending=1; shift; fi
root=$(cd "$(dirname "$0")/.." && pwd)
sweep=$(realpath -m "${1:-$root/sweeps/reference}")
vibrheo=$(realpath -m "${2:-$root/build/app/vibrheo}")
python=${VIBRHEO_PYTHON:-/usr/bin/python3}
[ -x "$vibrheo" ] || { echo "error: $vibrheo is not an executable (build the vibrheo target, or give its path as the second argument)" >&2; exit 2; }
[ -d "$sweep/runs" ] || { echo "error: $sweep is not a sweep folder (no runs/)" >&2; exit 2; }

state=$("$vibrheo" sweep --config "$root/data/reference-sweep.toml" --dry-run --out "$sweep" | tail -1)
echo "$state"
pending=$(sed -n 's/.* \([0-9][0-9]*\) pending.*/\1/p' <<< "$state")
if [ "${pending:-0}" != 0 ] && [ $allow_pending = 0 ]; then
  echo "error: $sweep has $pending pending runs: finish the sweep, or pass --allow-pending for an intermediate calibration" >&2
  exit 2
fi

stage=$(mktemp -d "$root/data/.reference-stage.XXXXXX")
# On success the stage is emptied into place and removed; on a failure it is kept (the fit alone takes tens of
# minutes) and its path printed: rerun the failed step by hand from it.
trap 'if [ -n "$stage" ] && [ -d "$stage" ]; then echo "reference_calibration: a step failed; its outputs so far are in $stage" >&2; fi' EXIT
# The records in SWEEP_DIR and, for the runs it has no record of, the rows of the committed dataset (the sweep
# file's `known`): a sweep resumed on a fresh clone calibrates on everything done so far. Run from the repository's
# root so that the rows' origins name data/reference-dataset.h5, not this machine's path.
(cd "$root" && "$vibrheo" dataset build "$sweep" --config data/reference-sweep.toml \
  --out "$stage/reference-dataset.h5" --series-points 200)
# The fit runs inside the stage, on the dataset's own name, so that the law's "source" names the dataset and not
# this temporary folder (the law is built into the library as its default).
# --compare-forms: the law's form is the candidate with the lowest cross-validated error (docs/calibration.md,
# "Law forms"; about 10 - 20 minutes on two cores), its cross-validation recorded in the law file.
(cd "$stage" && "$vibrheo" fit reference-dataset.h5 --out reference-law.json --json --bootstrap 200 --seed 1 --restage 5 \
  --anchor-single-pressure --compare-forms > reference-fit.json)
mkdir "$stage/figures"
"$python" "$root/scripts/plot_calibration.py" "$stage/reference-dataset.h5" --fit "$stage/reference-fit.json" \
  --vibrheo "$vibrheo" --out-dir "$stage/figures" --prefix calibration-
# The cross-validation's figures, from the numbers the fit wrote (docs/calibration.md, "Cross-validation",
# "Law forms", "Vibration and shear rate", "The paper's experimental anchor").
"$python" "$root/scripts/plot_cross_validation.py" "$stage/reference-fit.json" --out "$stage/figures/calibration-cross-validation.png"
"$python" "$root/scripts/plot_law_forms.py" "$stage/reference-fit.json" --out "$stage/figures/calibration-law-forms.png"
"$python" "$root/scripts/plot_gate_scans.py" "$stage/reference-fit.json" --out "$stage/figures/calibration-gate-scans.png"
"$python" "$root/scripts/plot_vibrated_mu_of_I.py" "$stage/reference-fit.json" --out "$stage/figures/calibration-vibrated-mu-of-I.png"
"$vibrheo" law --law builtin:paper-figures --out "$stage/paper-figures-law.json" 2>/dev/null
"$python" "$root/scripts/compare_with_paper.py" "$stage/reference-fit.json" --dataset "$stage/reference-dataset.h5" \
  --law "$stage/reference-law.json" --against-law "$stage/paper-figures-law.json" --out "$stage/reference-comparison.md"
# The table into a copy of docs/calibration.md, between its markers.
"$python" "$root/scripts/splice_between_markers.py" "$root/docs/calibration.md" "$stage/reference-comparison.md" "$stage/calibration.md" comparison
# Every step succeeded: into place (each a rename within one file system).
for f in reference-dataset.h5 reference-law.json reference-fit.json reference-comparison.md; do
  mv -f "$stage/$f" "$root/data/$f"
done
for f in "$stage"/figures/*.png; do mv -f "$f" "$root/docs/figures/$(basename "$f")"; done
mv -f "$stage/calibration.md" "$root/docs/calibration.md"
rm -rf "$stage"
stage=""
echo "reference calibration: data/reference-{dataset.h5,law.json,fit.json,comparison.md}, docs/figures/calibration-*.png, docs/calibration.md"
