#!/usr/bin/env python3
"""The acceleration gate at low frequency: mu_s/mu_s0 against Gamma for the low-f_tilde runs, measured and as the
fitted law gives it, beside the experimental anchor the paper's Fig. 1(d) uses (docs/calibration.md, "The
paper's experimental anchor").

Usage: plot_gate_scans.py FIT_JSON --out PNG [--f-tilde-max F]

FIT_JSON is the output of `vibrheo fit DATASET --json` (its "law_predictions": every run's state, measured and
predicted mu/mu_s0). The runs with 0 < f_tilde <= F (default 0.2) and Gamma < 30 are grouped by (e_n, p_tilde,
A_tilde^2/p_tilde): points measured (with the run's error bar), line the law. Dijksman et al. (PRL 2011, sheared
weakly vibrated beds) find mu_s ~ 0 for Gamma > 1 (as the paper reports it; the paper's figure values are not in
its text): shown as the shaded region Gamma > 1. Needs python3-matplotlib.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from fit_json import load_fit  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fit_json")
    ap.add_argument("--out", required=True)
    ap.add_argument("--f-tilde-max", type=float, default=0.2)
    a = ap.parse_args()
    _, (rows,) = load_fit(a.fit_json, ["law_predictions"])
    pts = [r for r in rows if 0.0 < r["f_tilde"] <= a.f_tilde_max and 0.0 < r["Gamma"] < 30.0]
    if not pts:
        sys.exit(f"error: {a.fit_json}: no run with 0 < f_tilde <= {a.f_tilde_max} and Gamma < 30")
    groups = sorted({(r["e_n"], r["p_tilde"], round(r["A2_over_p"], 6)) for r in pts})
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.axvspan(1.0, 30.0, color="0.9", zorder=0, label="Dijksman et al. 2011: mu_s ~ 0 for Gamma > 1")
    cmap = plt.get_cmap("tab10")
    for k, g in enumerate(groups):
        sel = sorted((r for r in pts if (r["e_n"], r["p_tilde"], round(r["A2_over_p"], 6)) == g), key=lambda r: r["Gamma"])
        c = cmap(k % 10)
        label = f"e_n {g[0]:g}, p~ {g[1]:g}, A~^2/p~ {g[2]:g}"
        ax.errorbar([r["Gamma"] for r in sel], [r["measured"] for r in sel], yerr=[r["stderr"] for r in sel],
                    fmt="o", color=c, ms=5, label=label + " (DEM)")
        ax.plot([r["Gamma"] for r in sel], [r["predicted"] for r in sel], "-", color=c, lw=1.5, alpha=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("Gamma = A (2 pi f)^2 rho d / p")
    ax.set_ylabel("mu_s / mu_s0")
    ax.set_ylim(-0.05, 1.25)
    ax.set_title(f"Low-frequency runs (f~ <= {a.f_tilde_max:g}): DEM points, the fitted law as lines", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
