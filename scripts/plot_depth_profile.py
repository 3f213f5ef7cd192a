#!/usr/bin/python3
"""Plot a depth profile from `vibrheo scenario --depth FROM:TO:STEP --rho-bulk R --csv`:
Gamma, A_tilde^2/p_tilde and the Melosh ratio against depth, and mu_s/mu_s0 with the three verdicts.

    vibrheo scenario --depth 0:50:1 --rho-bulk 1800 --csv > profile.csv
    scripts/plot_depth_profile.py profile.csv --out profile.png
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("csv")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    with open(args.csv) as f:
        rows = list(csv.DictReader(f))
    z = [float(r["z_m"]) for r in rows]
    col = lambda name: [float(r[name]) for r in rows]
    fig, (ax_g, ax_w) = plt.subplots(1, 2, figsize=(9, 5), sharey=True)
    ax_g.semilogx(col("Gamma"), z, label="Gamma")
    ax_g.semilogx(col("A2_over_p"), z, label="A~^2/p~")
    ax_g.semilogx(col("melosh_ratio"), z, label="Melosh ratio")
    ax_g.axvline(1.0, color="k", lw=0.5, ls="--")
    ax_g.set_xlabel("group value")
    ax_g.set_ylabel("depth z [m]")
    ax_g.invert_yaxis()
    ax_g.legend()
    ax_w.plot(col("mu_s_ratio"), z, color="k", label="mu_s/mu_s0 (vibrheo)")
    for name, x, color in (("dijksman", 1.05, "tab:blue"), ("melosh", 1.10, "tab:green"), ("vibrheo", 1.15, "tab:red")):
        zs = [zz for zz, r in zip(z, rows) if r[name] == "1"]
        ax_w.scatter([x] * len(zs), zs, s=6, color=color, label=f"weakened: {name}")
    ax_w.set_xlim(0, 1.2)
    ax_w.set_xlabel("mu_s / mu_s0")
    ax_w.legend(fontsize=8, loc="lower left")
    fig.suptitle("vibrheo scenario: weakening down the column")
    fig.tight_layout()
    fig.savefig(args.out, dpi=130)


if __name__ == "__main__":
    main()
