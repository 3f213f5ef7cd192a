#!/usr/bin/env python3
"""Error against cost of the 1D Bagnold layer: relative L2 error against degrees of freedom and wall time.

    python3 scripts/plot_fem_convergence.py FEM_BAGNOLD.json OUT.png

FEM_BAGNOLD.json is the output of `bench/fem-bagnold --json`.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, out):
    with open(path) as f:
        rows = json.load(f)["rows"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    for grading in sorted({r["grading"] for r in rows}, reverse=True):
        for degree in sorted({r["degree"] for r in rows}):
            sel = [r for r in rows if r["grading"] == grading and r["degree"] == degree and r["l2_error"]]
            style = "-o" if grading > 1 else "--s"
            label = "Q%d, %s" % (degree, "graded" if grading > 1 else "uniform")
            a.loglog([r["dofs"] for r in sel], [r["l2_error"] for r in sel], style, ms=4, label=label)
            b.loglog([r["wall_s"] for r in sel], [r["l2_error"] for r in sel], style, ms=4, label=label)
    a.set_xlabel("degrees of freedom")
    b.set_xlabel("wall time of the solve [s] (one core)")
    for ax in (a, b):
        ax.set_ylabel("relative L2 error of u")
        ax.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=8)
    fig.suptitle("Steady Bagnold layer (1D): error against resolution and cost")
    fig.tight_layout()
    fig.savefig(out, dpi=130)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
