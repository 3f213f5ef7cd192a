#!/usr/bin/python3
"""Plot a DEM cross-check folder written by bench/lammps_crosscheck: F_tau/F_p against strain from vibrheo's
run record and LAMMPS's series, started from the same prepared cell.

    scripts/plot_crosscheck.py bench/results/lammps-crosscheck-n2000-seed2 --out docs/figures/crosscheck.png
"""
import argparse
import json
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folder")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    with open(os.path.join(args.folder, "crosscheck.json")) as f:
        summary = json.load(f)
    with h5py.File(os.path.join(args.folder, "vibrheo_run.h5"), "r") as f:
        F_p = f["parameters"].attrs["F_p"]
        gamma_dot = f["parameters"].attrs["top_wall_velocity"] / f["parameters"].attrs["H_prepared"]
        dt = f["parameters"].attrs["dt"]
        ours_strain = f["observables/strain/value"][:]
        ours_mu = f["observables/F_tau/value"][:] / F_p
    steps, lammps_mu = [], []
    with open(os.path.join(args.folder, "lammps_series.txt")) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            cols = line.split()
            steps.append(float(cols[0]))
            lammps_mu.append(float(cols[1]) / F_p)
    lammps_strain = [gamma_dot * s * dt for s in steps]
    fig, ax = plt.subplots(figsize=(8, 4))
    for name, x, y, color in (("vibrheo", ours_strain, ours_mu, "tab:red"), ("LAMMPS", lammps_strain, lammps_mu, "tab:blue")):
        s = summary["vibrheo" if name == "vibrheo" else "lammps"]
        ax.plot(x, y, lw=0.7, color=color, label=f"{name}: mu = {s['mu']:.4f} +- {s['mu_stderr']:.4f}")
        ax.axhline(s["mu"], color=color, ls="--", lw=1)
    ax.set_xlabel("shear strain")
    ax.set_ylabel("F_tau / F_p")
    ax.set_title(f"Same cell, same start: {summary['n_particles']} grains, I = {summary['I_target']}, "
                 f"p~ = {summary['p_tilde']}, e_n = {summary['e_n']} "
                 f"(difference {summary['difference_in_combined_stderr']:.2f} combined s.e.)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=130)


if __name__ == "__main__":
    main()
