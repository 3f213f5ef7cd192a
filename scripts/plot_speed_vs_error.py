#!/usr/bin/env python3
"""Plot of the speed-against-error study: mu with its error bar against the wall time it cost.

    python3 scripts/plot_speed_vs_error.py STUDY.json OUT.png

STUDY.json is the output of `bench/speed-vs-error --json`; the reference's mu is drawn with a 1 % band.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(study_path, out_path):
    with open(study_path) as f:
        study = json.load(f)
    runs = {}
    for row in study["rows"]:
        runs.setdefault(row["run"], []).append(row)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, rows in sorted(runs.items()):
        t = [r["wall_s"] for r in rows]
        mu = [r["mu"] for r in rows]
        err = [r["mu_stderr"] for r in rows]
        ax.errorbar(t, mu, yerr=err, marker="o", ms=4, capsize=2, label=name)
    ref = study.get("reference")
    if ref:
        ax.axhspan(0.99 * ref["mu"], 1.01 * ref["mu"], color="0.85", label="reference +- 1 %")
        ax.axhline(ref["mu"], color="0.4", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("wall time on one core [s] (strain windows 0.5 ... 6)")
    ax.set_ylabel("mu = <F_tau> / F_p")
    ax.set_title("Standard cell (I 1e-3, p~ 1e-3, e_n 0.5): accuracy against cost")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out_path, dpi=130)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
