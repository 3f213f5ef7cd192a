#!/usr/bin/env python3
"""The law forms side by side: predicted against measured mu/mu_s0 of every left-out run, one panel per form
(docs/calibration.md, "Law forms").

Usage: plot_law_forms.py FIT_JSON --out PNG

FIT_JSON is the output of `vibrheo fit DATASET --compare-forms --json` (its "forms": each form's name, parameter
count, cv_rms, cv_max and cv_predictions). Points coloured by e_n, the line of perfect prediction and the band
|d| <= 0.1; each panel's title gives the form, its parameters and its RMS and max; the chosen form is marked.
Needs python3-matplotlib.
"""
import argparse
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from law_form_name import changed_choices  # noqa: E402
from fit_json import load_fit  # noqa: E402


def short(form):
    """The choices that differ from the paper's, or 'paper'."""
    return ", ".join(changed_choices(form)) or "paper (separable gates, power law)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fit_json")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    _, (forms,) = load_fit(a.fit_json, ["forms"], "`vibrheo fit --compare-forms --json`")
    forms = [f for f in forms if f["fitted"] and f["cv_predictions"]]
    if not forms:
        sys.exit(f"error: {a.fit_json}: no form was fitted and cross-validated")
    ncol = min(3, len(forms))
    nrow = math.ceil(len(forms) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.3 * ncol, 4.3 * nrow), squeeze=False)
    everything = [p for f in forms for p in f["cv_predictions"]]
    lo = min(0.0, min(min(p["measured"], p["predicted"]) for p in everything)) - 0.05
    hi = max(1.2, max(max(p["measured"], p["predicted"]) for p in everything)) + 0.05
    ens = sorted({p["e_n"] for p in everything})
    cmap = plt.get_cmap("plasma")
    colour = {e: cmap(0.1 + 0.75 * i / max(len(ens) - 1, 1)) for i, e in enumerate(ens)}
    for k, f in enumerate(forms):
        ax = axes[k // ncol][k % ncol]
        for e in ens:
            pts = [p for p in f["cv_predictions"] if p["e_n"] == e]
            ax.scatter([p["measured"] for p in pts], [p["predicted"] for p in pts], s=10, color=colour[e],
                       alpha=0.8, label=f"e_n = {e:g}")
        ax.plot([lo, hi], [lo, hi], "k-", lw=1)
        ax.fill_between([lo, hi], [lo - 0.1, hi - 0.1], [lo + 0.1, hi + 0.1], color="0.88", zorder=0)
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_aspect("equal")
        mark = " (chosen)" if f["chosen"] else ""
        ax.set_title(f"{short(f['form'])}{mark}\n{f['n_parameters']} parameters: RMS {f['cv_rms']:.3f}, "
                     f"max {f['cv_max']:.3f}", fontsize=8)
        ax.set_xlabel("measured mu/mu_s0 (left out)", fontsize=8)
        ax.set_ylabel("predicted", fontsize=8)
    for k in range(len(forms), nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    axes[0][0].legend(fontsize=7, loc="upper left")
    fig.suptitle("Law forms, cross-validated on the same folds (leave one Gamma scan out); band |d| <= 0.1",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
