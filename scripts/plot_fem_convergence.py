#!/usr/bin/env python3
"""Error against cost of the steady Bagnold chute, in 1D and as the 2D strip: relative L2 error against degrees
of freedom and against the wall time of the solve.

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
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.6))
    colours = {1: "tab:blue", 2: "tab:orange", 3: "tab:green"}
    for solver in ("1D", "2D"):
        for grading in (2.0, 1.0):
            for degree in (1, 2, 3):
                sel = [r for r in rows if r.get("solver", "1D") == solver and r["grading"] == grading
                       and r["degree"] == degree and r["l2_error"]]
                if not sel:
                    continue
                marker = "o" if solver == "1D" else "^"
                line = "-" if grading > 1 else ":"
                label = "%s Q%d %s" % (solver, degree, "graded" if grading > 1 else "uniform")
                kw = dict(color=colours[degree], marker=marker, linestyle=line, ms=4, label=label,
                          alpha=1.0 if solver == "1D" else 0.75)
                a.loglog([r["dofs"] for r in sel], [r["l2_error"] for r in sel], **kw)
                b.loglog([r["wall_s"] for r in sel], [r["l2_error"] for r in sel], **kw)
    a.set_xlabel("degrees of freedom")
    b.set_xlabel("wall time of the solve [s] (one core)")
    for ax in (a, b):
        ax.set_ylabel("relative L2 error of u")
        ax.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=7, ncol=2)
    fig.suptitle("Steady Bagnold chute, 1D layer and 2D periodic strip: error against resolution and cost")
    fig.tight_layout()
    fig.savefig(out, dpi=130)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
