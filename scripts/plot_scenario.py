#!/usr/bin/env python3
"""Plots of a field scenario written by `vibrheo run` (docs/scenarios.md).

Usage: plot_scenario.py DIR [--quiet]

Reads DIR/summary.json, column.csv, fem.csv, motion.csv, phase.csv (and newmark.csv for a slope) and writes:
  depth-profile.png   the groups Gamma, A_tilde^2/p_tilde, f_tilde, Melosh's ratio and mu_s/mu_s0 against depth,
                      each with the threshold its framework uses
  verdicts.png        the depths each framework predicts to weaken, and the fraction of the law's parameter
                      draws that weaken at each depth
  slip-history.png    the ground motion and the FEM slip (with Newmark and the Jibson band for a slope)
  phase-diagram.png   the paper's phase plane (Gamma, A_tilde^2/p_tilde) with the law's mu_s/mu_s0, the classic
                      criteria, and the column's points coloured by which frameworks predict weakening
Needs python3-matplotlib and python3-numpy (Debian).
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.DictReader(lines))
    if not rows:
        return {}
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def depth_profile(d, col, out):
    z = col["z_m"]
    fig, axes = plt.subplots(1, 5, figsize=(15, 5), sharey=True)
    panels = [
        ("Gamma", "Gamma", [(1.0, "Dijksman: 1"), (0.1, "no weakening below 0.1")]),
        ("A2_over_p", "A~^2/p~", []),
        ("f_tilde", "f~", [(1.0, "elastic cut-off 1")]),
        ("melosh_ratio", "(A~ Gamma/p~)^1/2", [(1.0, "Melosh: 1")]),
        ("mu_s_ratio", "mu_s/mu_s0 (law)", [(0.5, "weakened below 0.5")]),
    ]
    for ax, (key, label, lines) in zip(axes, panels):
        x = col[key]
        if key == "mu_s_ratio":
            ax.plot(x, z, "k-")
            ax.set_xlim(0, 1.05)
        else:
            ax.loglog(np.maximum(x, 1e-300), z, "k-")
        for v, text in lines:
            ax.axvline(v, color="C3", ls="--", lw=1)
            ax.text(v, z.max(), " " + text, color="C3", fontsize=7, rotation=90, va="top")
        ax.set_xlabel(label)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_yscale("log")
    axes[0].invert_yaxis()
    axes[0].set_ylabel("depth z [m]")
    fig.suptitle(d.get("name") or d["kind"])
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def verdicts(d, col, out):
    z = col["z_m"]
    fig, (ax, axp) = plt.subplots(1, 2, figsize=(9, 5), sharey=True, gridspec_kw={"width_ratios": [3, 2]})
    names = [("dijksman", "Dijksman (Gamma > 1)"), ("melosh", "Melosh"), ("vibrheo", "vibrheo law")]
    for i, (key, label) in enumerate(names):
        w = col[key] > 0.5
        ax.scatter(np.full(w.sum(), i), z[w], marker="s", color="C3", s=18, label="weakens" if i == 0 else None)
        ax.scatter(np.full((~w).sum(), i), z[~w], marker="s", color="0.8", s=18, label="not weakened" if i == 0 else None)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels([n[1] for n in names], fontsize=8)
    ax.set_yscale("log")
    ax.invert_yaxis()
    ax.set_ylabel("depth z [m]")
    ax.legend(fontsize=8, loc="lower left")
    axp.plot(col["weakened_probability"], z, "C0-")
    axp.set_xlim(-0.02, 1.02)
    axp.set_xlabel("fraction of law draws that weaken")
    u = d["uncertainty"]
    axp.set_title(f"{u['samples']} draws" if u["samples"] else "nominal law only", fontsize=9)
    for a in (ax, axp):
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def slip_history(d, fem, motion, newmark, newmark_reversed, out):
    fig, (axa, axs) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, gridspec_kw={"height_ratios": [1, 2]})
    axa.plot(motion["t_s"], motion["a_m_s2"], "0.3", lw=0.6)
    axa.set_ylabel("a(t) [m/s^2]")
    if "slope" in d:
        axa.axhline(d["slope"]["critical_acceleration"], color="C3", ls="--", lw=1, label="a_c")
        axa.legend(fontsize=8)
    if fem and "slope" in d and "bulk_displacement_m" in fem:
        # A slope: the layer's bulk is the block's analogue; the surface may carry a sheared skin's slip.
        axs.plot(fem["t_s"], fem["bulk_displacement_m"], "C0-", label="vibrheo 1D FEM, the layer's bulk")
        top = np.asarray(fem["slip_m"])
        if np.nanmax(np.abs(top)) <= 3.0 * max(np.nanmax(np.abs(fem["bulk_displacement_m"])), 1e-12):
            axs.plot(fem["t_s"], top, "C0:", lw=1, label="vibrheo 1D FEM, its surface")
    elif fem:
        axs.plot(fem["t_s"], fem["slip_m"], "C0-", label="vibrheo 1D FEM")
    if newmark:
        axs.plot(newmark["t_s"], newmark["displacement_m"], "C1--", label="Newmark rigid block (record as given)")
    if newmark_reversed:
        axs.plot(newmark_reversed["t_s"], newmark_reversed["displacement_m"], "C1:", label="Newmark (record reversed)")
    if "slope" in d and d["slope"].get("jibson_2sigma"):
        lo, hi = d["slope"]["jibson_2sigma"]
        t1 = motion["t_s"][-1]
        axs.fill_between([0, t1], [lo, lo], [hi, hi], color="C2", alpha=0.15, label="Jibson (2007) +-2 sigma")
        axs.axhline(d["slope"]["jibson_median"], color="C2", lw=1)
    axs.set_xlabel("t [s]")
    axs.set_ylabel("slip [m]")
    axs.grid(True, alpha=0.3)
    axs.legend(fontsize=8)
    fig.suptitle(d["fem"]["setup"][:110], fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def phase_diagram(d, col, phase, p_tilde, out):
    fig, ax = plt.subplots(figsize=(7, 5.5))
    G = np.unique(phase["Gamma"])
    H = np.unique(phase["A2_over_p"])
    W = phase["mu_s_ratio"].reshape(len(G), len(H)).T
    cs = ax.contourf(G, H, W, levels=np.linspace(0, 1, 11), cmap="viridis")
    fig.colorbar(cs, ax=ax, label=f"law's mu_s/mu_s0 (p~ = {p_tilde:.2g}, f~ = 0.1)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.axvline(1.0, color="w", ls="--", lw=1)
    ax.text(1.1, H[1], "Dijksman Gamma = 1", color="w", fontsize=7, rotation=90, va="bottom")
    if "melosh_ratio" in phase:  # Melosh's (A~ Gamma/p~)^(1/2) = 1 as the C++ code evaluated it
        M = phase["melosh_ratio"].reshape(len(G), len(H)).T
        if M.min() < 1.0 < M.max():
            ax.contour(G, H, M, levels=[1.0], colors="w", linestyles=":", linewidths=1.2)
            ax.plot([], [], "w:", lw=1.2, label="Melosh = 1 (at this p~)")
    colours = {(0, 0, 0): "0.6", (0, 1, 0): "C1", (1, 1, 0): "C3", (0, 1, 1): "m", (1, 1, 1): "r", (1, 0, 0): "C4",
               (0, 0, 1): "C2", (1, 0, 1): "C5"}
    seen = set()
    for i in range(len(col["z_m"])):
        key = (int(col["dijksman"][i]), int(col["melosh"][i]), int(col["vibrheo"][i]))
        label = None
        if key not in seen:
            seen.add(key)
            names = [n for n, k in zip(("Dijksman", "Melosh", "vibrheo"), key) if k]
            label = "weakens: " + (", ".join(names) if names else "none")
        ax.scatter(col["Gamma"][i], col["A2_over_p"][i], color=colours.get(key, "k"), s=16, edgecolor="k", lw=0.3,
                   label=label, zorder=3)
    ax.set_xlim(G.min(), G.max())
    ax.set_ylim(H.min(), H.max())
    ax.set_xlabel("Gamma")
    ax.set_ylabel("A~^2/p~")
    ax.set_title("the scenario's column on the paper's phase diagram", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    try:
        with open(os.path.join(a.dir, "summary.json")) as f:
            d = json.load(f)
        col = read_csv(os.path.join(a.dir, "column.csv"))
        fem = read_csv(os.path.join(a.dir, "fem.csv"))
        motion = read_csv(os.path.join(a.dir, "motion.csv"))
        phase = read_csv(os.path.join(a.dir, "phase.csv"))
        with open(os.path.join(a.dir, "phase.csv")) as f:
            p_tilde = float(f.readline().split("p_tilde = ")[1].split(",")[0])
        nm_path = os.path.join(a.dir, "newmark.csv")
        newmark = read_csv(nm_path) if os.path.exists(nm_path) else {}
        nr_path = os.path.join(a.dir, "newmark-reversed.csv")
        newmark_reversed = read_csv(nr_path) if os.path.exists(nr_path) else {}
    except (OSError, KeyError, ValueError, IndexError) as e:
        sys.exit(f"plot_scenario.py: {a.dir}: not a complete scenario output ({e})")
    written = []
    for name, fn in [
        ("depth-profile.png", lambda o: depth_profile(d, col, o)),
        ("verdicts.png", lambda o: verdicts(d, col, o)),
        ("slip-history.png", lambda o: slip_history(d, fem, motion, newmark, newmark_reversed, o)),
        ("phase-diagram.png", lambda o: phase_diagram(d, col, phase, p_tilde, o)),
    ]:
        path = os.path.join(a.dir, name)
        tmp = path + ".tmp.png"
        fn(tmp)
        os.replace(tmp, path)  # atomic: a plot is complete or absent
        written.append(path)
    if not a.quiet:
        for w in written:
            print("wrote", w)


if __name__ == "__main__":
    main()
