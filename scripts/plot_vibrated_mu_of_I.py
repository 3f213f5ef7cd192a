#!/usr/bin/env python3
"""Vibration and shear rate together: mu/mu_s0 against I along the dataset's mu(I) curves, unvibrated and vibrated,
measured and as the fitted law gives it (docs/calibration.md, "Vibration and shear rate").

Usage: plot_vibrated_mu_of_I.py FIT_JSON --out PNG [--min-points N]

FIT_JSON is the output of `vibrheo fit DATASET --json` (its "law_predictions": every run's state, its inertial
number, measured and predicted mu/mu_s0). A curve is the runs that share (e_n, p_tilde, A_tilde^2/p_tilde, Gamma)
and span at least N (default 3) distinct I: points measured (with the run's error bar), line the law at the same
runs. The script computes nothing but the grouping. Needs python3-matplotlib.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from fit_json import load_fit  # noqa: E402


def key(r):
    return (r["e_n"], r["p_tilde"], round(r["A2_over_p"], 6), round(r["Gamma"], 3))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fit_json")
    ap.add_argument("--out", required=True)
    ap.add_argument("--min-points", type=int, default=3)
    a = ap.parse_args()
    j, (rows,) = load_fit(a.fit_json, ["law_predictions"])
    groups = {}
    for r in rows:
        groups.setdefault(key(r), []).append(r)
    curves = {k: sorted(v, key=lambda r: r["I"]) for k, v in groups.items()
              if len({round(r["I"], 8) for r in v}) >= a.min_points}
    if not curves:
        sys.exit(f"error: {a.fit_json}: no group of runs with {a.min_points} or more distinct I")
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    cmap = plt.get_cmap("tab10")
    for k, (g, sel) in enumerate(sorted(curves.items())):
        c = cmap(k % 10)
        shaken = f"A~^2/p~ {g[2]:g}, Gamma {g[3]:.3g}" if g[2] > 0 else "unvibrated"
        label = f"e_n {g[0]:g}, p~ {g[1]:g}, {shaken}"
        ax.errorbar([r["I"] for r in sel], [r["measured"] for r in sel], yerr=[r["stderr"] for r in sel],
                    fmt="o", color=c, ms=5, label=label + " (DEM)")
        ax.plot([r["I"] for r in sel], [r["predicted"] for r in sel], "-", color=c, lw=1.5, alpha=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("I = gamma_dot d sqrt(rho/p)")
    ax.set_ylabel("mu / mu_s0")
    form = j.get("form", "paper")
    ax.set_title(f"mu(I) curves: DEM points, the fitted law as lines\n(form {form})", fontsize=8)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    sys.exit(main())
