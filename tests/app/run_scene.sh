#!/usr/bin/env bash
# `vibrheo run SCENE` end to end: exit 0, the report with every section, summary.json, the CSV data and, when
# Debian's python3-matplotlib is there, the four PNGs; nothing on stderr under --quiet. Usage: run_scene.sh VIBRHEO SCENE|default OUT
set -euo pipefail
exe=$1 scene=$2 out=$3
rm -rf "$out"
args=(run --out "$out" --quiet)
[ "$scene" = default ] || args=(run "$scene" --out "$out" --quiet)
if ! "$exe" "${args[@]}" 2> "$out.stderr"; then
  echo "vibrheo ${args[*]} failed:" >&2; cat "$out.stderr" >&2; exit 1
fi
# Under --quiet nothing reaches stderr: SUNDIALS' warnings go to the report, not the terminal.
if [ -s "$out.stderr" ]; then echo "stderr under --quiet:" >&2; cat "$out.stderr" >&2; exit 1; fi
rm -f "$out.stderr"
for f in report.md summary.json column.csv fem.csv motion.csv phase.csv; do
  [ -s "$out/$f" ] || { echo "missing $out/$f" >&2; exit 1; }
done
for s in "## Inputs" "## Dimensionless groups" "## Verdicts" "## Uncertainty" "## Law and validity envelope" \
         "## FEM response" "## What was active and why" "## Figures"; do
  grep -q "^$s" "$out/report.md" || { echo "report.md lacks '$s'" >&2; exit 1; }
done
if /usr/bin/python3 -c "import matplotlib, numpy" 2>/dev/null; then
  for f in depth-profile.png verdicts.png slip-history.png phase-diagram.png; do
    [ -s "$out/$f" ] || { echo "missing $out/$f" >&2; exit 1; }
    grep -q "($f)" "$out/report.md" || { echo "report.md does not show $f" >&2; exit 1; }
  done
fi
echo "ok: $scene"
