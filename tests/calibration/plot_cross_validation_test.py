#!/usr/bin/python3
"""ctest: scripts/plot_cross_validation.py draws the figure from a fit's cross-validation JSON and refuses others.

    tests/calibration/plot_cross_validation_test.py --script scripts/plot_cross_validation.py --work DIR

Exit code 77 (skipped) when python3 lacks matplotlib.
"""
import argparse
import json
import os
import subprocess
import sys

try:
    import matplotlib  # noqa: F401
except ImportError as e:
    print(f"skipped: {sys.executable} lacks matplotlib ({e})")
    sys.exit(77)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--script", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    preds = [{"name": f"r{k}", "group": "g", "e_n": e, "p_tilde": p, "A2_over_p": 1.0, "Gamma": 30.0,
              "f_tilde": 0.5, "I": 1e-3, "measured": m, "predicted": m + 0.02, "stderr": 0.01}
             for k, (e, p, m) in enumerate([(0.2, 1e-4, 0.5), (0.2, 1e-3, 0.9), (0.8, 1e-4, 0.1)])]
    fit = {"cv_predictions": preds, "cv_rms": 0.02, "cv_max": 0.02,
           "cv_by_group": [{"group": "e_n 0.2", "n": 2, "rms": 0.02, "max": 0.02}]}
    good = os.path.join(a.work, "fit.json")
    with open(good, "w") as f:
        json.dump(fit, f)
    png = os.path.join(a.work, "cv.png")
    if os.path.exists(png):
        os.remove(png)
    ok = subprocess.run([sys.executable, a.script, good, "--out", png]).returncode == 0
    ok = ok and os.path.getsize(png) > 1000
    print(("ok" if ok else "FAILED") + ": the figure is drawn")
    plain = os.path.join(a.work, "plain.json")
    with open(plain, "w") as f:
        json.dump({"mu_s0": 0.1}, f)
    r = subprocess.run([sys.executable, a.script, plain, "--out", png], capture_output=True, text=True)
    refused = r.returncode != 0 and "--cross-validate --json" in r.stderr and plain in r.stderr
    print(("ok" if refused else "FAILED") + ": a fit JSON without cross-validation is refused, naming the file")
    return 0 if ok and refused else 1


if __name__ == "__main__":
    sys.exit(main())
