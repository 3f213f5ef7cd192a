#!/usr/bin/python3
"""ctest: the reference sweep resumes on a fresh clone without rerunning what data/ holds.

    tests/calibration/reference_resume_test.py --vibrheo EXE --root REPO --work DIR

With no sweep folder at all (a fresh clone has no records):
  1. `vibrheo sweep --config data/reference-sweep.toml --dry-run --json` reports every run of
     data/reference-dataset.h5 as done, taken from that dataset;
  2. a real sweep of part of the reference design (its [sweep] and [cell], the mu_s0 block) in an empty folder
     runs none of its runs (all are in the dataset) and ends within a minute;
  3. `vibrheo dataset build` of that folder with the reference design, then `vibrheo fit` with the options of
     scripts/reference_calibration.sh and the committed law's form, reproduces data/reference-law.json (every
     key but the cross-validation record and the note that the form comparison writes).
Exit code 77 (skipped) when python3 lacks h5py.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys

try:
    import h5py
except ImportError as e:
    print(f"skipped: {sys.executable} lacks h5py ({e})")
    sys.exit(77)

failures = []


def check(cond, what):
    print(("ok: " if cond else "FAILED: ") + what)
    if not cond:
        failures.append(what)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vibrheo", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    data = os.path.join(a.root, "data")
    sweep_file = os.path.join(data, "reference-sweep.toml")
    dataset = os.path.join(data, "reference-dataset.h5")
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)

    with h5py.File(dataset) as f:
        names = [n.decode() if isinstance(n, bytes) else n for n in f["table/name"][:]]

    # 1. The dry run with no folder.
    out = subprocess.run([a.vibrheo, "sweep", "--config", sweep_file, "--dry-run", "--json"], check=True,
                         capture_output=True, text=True).stdout
    dry = json.loads(out)
    state = {r["name"]: r for r in dry["design"]}
    missing = [n for n in names if n not in state]
    not_done = [n for n in names if n in state and (state[n]["state"] != "done" or not state[n]["known_from"])]
    check(not missing, f"every dataset run is in the design ({len(missing)} missing: {missing[:3]})")
    check(not not_done, f"every dataset run is done from the dataset ({len(not_done)} not: {not_done[:3]})")
    check(dry["status"]["known"] >= len(names), f"status.known {dry['status']['known']} >= the dataset's {len(names)} rows")

    # 2. A real resume of part of the design in an empty folder.
    text = open(sweep_file).read()
    head = re.sub(r"(?m)^known = .*$", f'known = "{dataset}"', text[: text.index("[[grid]]")])
    check(f'known = "{dataset}"' in head, "the reference sweep file names its dataset as known")
    part = os.path.join(a.work, "part.toml")
    with open(part, "w") as f:
        f.write(head + '[[grid]]\nlabel = "mu_s0"\ne_n = [0.2, 0.5, 0.8]\np_tilde = [1e-4, 1e-3, 1e-2]\nA_tilde = 0\n')
    folder = os.path.join(a.work, "sweep")
    try:
        res = subprocess.run([a.vibrheo, "sweep", "--config", part, "--out", folder, "--json"], check=True,
                             capture_output=True, text=True, timeout=60).stdout
        r = json.loads(res)
        check(r["share"]["ran"] == 0 and r["share"]["skipped"] == 9,
              f"the resume ran {r['share']['ran']} and skipped {r['share']['skipped']} of 9 known runs")
        check(r["sweep"]["done"] == 9 and r["sweep"]["known"] == 9, "all 9 are done, from the dataset")
    except subprocess.TimeoutExpired:
        check(False, "the resume ended within 60 s (it ran runs the dataset holds)")

    # 3. dataset build + fit reproduce the committed law, from the dataset it was fitted on (the design with that
    #    one known dataset: runs made since are kept in another, for the next calibration).
    stage = os.path.join(a.work, "stage")
    os.makedirs(stage)
    fitted_on = os.path.join(a.work, "fitted-on.toml")
    with open(fitted_on, "w") as f:
        f.write(re.sub(r"(?m)^known = .*$", f'known = "{dataset}"', text))
    subprocess.run([a.vibrheo, "dataset", "build", folder, "--config", fitted_on, "--out",
                    os.path.join(stage, "reference-dataset.h5"), "--series-points", "200"], check=True)
    # The script compares the candidate forms by cross-validation (minutes): here the committed law's form is fitted
    # directly, and the law files are compared without what only the comparison writes (the cross-validation record
    # and the note of the forms' scores).
    committed = json.load(open(os.path.join(data, "reference-law.json")))
    form = committed.get("form", "paper")
    subprocess.run([a.vibrheo, "fit", "reference-dataset.h5", "--out", "reference-law.json", "--bootstrap", "200",
                    "--seed", "1", "--restage", "5", "--anchor-single-pressure", "--form", form], check=True, cwd=stage,
                   stdout=subprocess.DEVNULL)
    with h5py.File(os.path.join(stage, "reference-dataset.h5")) as f:
        origins = [o.decode() for o in f["table/origin"][:]]
    check(len(origins) == len(names) and all(o.startswith("known ") for o in origins),
          "every row of the rebuilt dataset names the known dataset it came from")
    def without_comparison(law):
        c = law.get("calibration", {})
        c.pop("cross_validation", None)
        c["notes"] = [n for n in c.get("notes", []) if not n.startswith("form chosen by cross-validated")]
        return law
    refit = json.load(open(os.path.join(stage, "reference-law.json")))
    same = json.dumps(without_comparison(refit), sort_keys=True) == json.dumps(without_comparison(committed), sort_keys=True)
    check(same, f"dataset build + fit --form {form} reproduce data/reference-law.json (all but the form comparison's record)")
    if failures:
        print(f"{len(failures)} checks failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
