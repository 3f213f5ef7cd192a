#!/usr/bin/env python3
"""The law's cross-validation: predicted against measured mu/mu_s0 for every left-out run (docs/calibration.md).

Usage: plot_cross_validation.py FIT_JSON --out PNG [--title TEXT]

FIT_JSON is the output of `vibrheo fit DATASET --cross-validate --json` (its cv_predictions, cv_rms, cv_max,
cv_by_group). One panel per e_n, the points coloured by p_tilde, with the run's error bar, the line of perfect
prediction and the band |d| <= 0.1; the title gives the RMS and max of every group. Needs python3-matplotlib.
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
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    _, (predictions, by_group, rms, worst) = load_fit(
        a.fit_json, ["cv_predictions", "cv_by_group", "cv_rms", "cv_max"], "`vibrheo fit --cross-validate --json`")
    groups = {g["group"]: g for g in by_group}
    if not predictions:
        sys.exit(f"error: {a.fit_json}: no left-out run was predicted")
    ens = sorted({p["e_n"] for p in predictions})
    pressures = sorted({p["p_tilde"] for p in predictions})
    cmap = plt.get_cmap("viridis")
    colour = {p: cmap(i / max(len(pressures) - 1, 1)) for i, p in enumerate(pressures)}
    fig, axes = plt.subplots(1, len(ens), figsize=(4.2 * len(ens), 4.4), squeeze=False)
    lo = min(0.0, min(min(p["measured"], p["predicted"]) for p in predictions)) - 0.05
    hi = max(1.2, max(max(p["measured"], p["predicted"]) for p in predictions)) + 0.05
    for ax, e in zip(axes[0], ens):
        for p_tilde in pressures:
            pts = [p for p in predictions if p["e_n"] == e and p["p_tilde"] == p_tilde]
            if not pts:
                continue
            ax.errorbar([p["measured"] for p in pts], [p["predicted"] for p in pts],
                        xerr=[p["stderr"] for p in pts], fmt="o", ms=4, color=colour[p_tilde], alpha=0.85,
                        label=f"p~ = {p_tilde:g}")
        ax.plot([lo, hi], [lo, hi], "k-", lw=1)
        ax.fill_between([lo, hi], [lo - 0.1, hi - 0.1], [lo + 0.1, hi + 0.1], color="0.85", zorder=0,
                        label="|d| <= 0.1")
        g = groups.get(f"e_n {e:g}")
        ax.set_title(f"e_n = {e:g}" + (f": RMS {g['rms']:.3f}, max {g['max']:.3f} ({g['n']} runs)" if g else ""),
                     fontsize=9)
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_xlabel("measured mu / mu_s0 (DEM, left out)")
        ax.set_aspect("equal")
    axes[0][0].set_ylabel("predicted mu / mu_s0 (law refitted without it)")
    axes[0][-1].legend(fontsize=7, loc="lower right")
    by_p = ", ".join(f"p~ {p:g}: {groups[f'p_tilde {p:g}']['rms']:.3f}" for p in pressures
                     if f"p_tilde {p:g}" in groups)
    fig.suptitle((a.title + "\n" if a.title else "") +
                 f"leave one scan out: RMS {rms:.3f}, max {worst:.3f}; RMS by pressure: {by_p}", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
