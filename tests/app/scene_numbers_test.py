#!/usr/bin/env python3
"""scripts/scene_numbers.py on the shipped scenes' `vibrheo run` outputs (the cli tests' run-NAME folders):
one column per scene, each row's text read from that scene's summary.json, and bad input refused.

Usage: scene_numbers_test.py --script scene_numbers.py NAME=DIR [NAME=DIR ...]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--script", required=True)
ap.add_argument("scenes", nargs="+")
a = ap.parse_args()
sys.path.insert(0, os.path.dirname(a.script))
import scene_numbers  # noqa: E402

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


summaries = {}
for arg in a.scenes:
    name, folder = arg.split("=", 1)
    with open(os.path.join(folder, "summary.json")) as f:
        summaries[name] = json.load(f)

out = subprocess.run([sys.executable, a.script, *a.scenes], capture_output=True, text=True)
check(out.returncode == 0, f"exit {out.returncode}: {out.stderr}")
lines = out.stdout.splitlines()
header = [c.strip() for c in lines[0].strip("|").split("|")]
check(header == ["quantity"] + [f"`{n}`" for n in summaries], f"header {header}")
rows = {}
for line in lines[2:]:
    cells = [c.strip() for c in line.strip("|").split("|")]
    check(len(cells) == len(header), f"row with {len(cells)} cells: {line}")
    rows[cells[0]] = dict(zip(summaries, cells[1:]))

for i, (name, s) in enumerate(summaries.items()):
    col = {label: r[name] for label, r in rows.items()}
    # The law's mu_s0 as the summary gives it.
    check(scene_numbers.g3(s["law"]["mu_s0"]) in col["law"], f"{name}: law {col['law']}")
    # Every framework's depths: "none" exactly when the summary has no interval.
    for key, label in [("dijksman", "weakens: Dijksman (Gamma > 1)"), ("melosh", "weakens: Melosh"),
                       ("vibrheo", "weakens: the law")]:
        intervals = s["weakened_depths"][key]
        check((col[label] == "none") == (not intervals), f"{name}: {label} = {col[label]} for {intervals}")
        for lo, hi in intervals:
            check(scene_numbers.g3(hi) in col[label], f"{name}: {label} lacks {hi}")
    fem = s["fem"]
    check(col["FEM: final slip (surface)"] == f"{scene_numbers.g3(fem['final_slip'])} m", f"{name}: slip")
    check(col["FEM: bulk displacement (mass-weighted median)"] ==
          f"{scene_numbers.g3(fem['final_bulk_displacement'])} m", f"{name}: bulk")
    if "slope" in s:
        ratio = fem["final_bulk_displacement"] / s["slope"]["newmark_displacement"]
        check(col["slope: FEM bulk / Newmark"] == f"{ratio:.2f}x", f"{name}: ratio {col['slope: FEM bulk / Newmark']}")
        check(scene_numbers.g3(s["slope"]["newmark_displacement"]) in col["slope: Newmark, as given / reversed"],
              f"{name}: Newmark")
    else:
        check(col["slope: FEM bulk / Newmark"] == "-", f"{name}: a slope row for a scene without a slope")

# Bad input: a folder without a summary, a file that is not a run summary, a malformed argument.
with tempfile.TemporaryDirectory() as tmp:
    r = subprocess.run([sys.executable, a.script, f"x={tmp}"], capture_output=True, text=True)
    check(r.returncode != 0 and os.path.join(tmp, "summary.json") in r.stderr, f"missing summary: {r.stderr}")
    with open(os.path.join(tmp, "summary.json"), "w") as f:
        json.dump({"format": "something-else"}, f)
    r = subprocess.run([sys.executable, a.script, f"x={tmp}"], capture_output=True, text=True)
    check(r.returncode != 0 and "not a vibrheo run summary" in r.stderr, f"foreign summary: {r.stderr}")
    r = subprocess.run([sys.executable, a.script, tmp], capture_output=True, text=True)
    check(r.returncode != 0 and "NAME=DIR" in r.stderr, f"argument without a name: {r.stderr}")

if failures:
    print("\n".join(failures))
    sys.exit(1)
print(f"ok: {len(summaries)} scenes, {len(rows)} rows")
