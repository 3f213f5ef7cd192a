#!/usr/bin/python3
"""Plot a vibrheo shear-cell run record (HDF5, H5MD layout): F_tau/F_p and H against strain,
with the steady-state window and mu +- its standard error (the paper's Fig. 1b).

    scripts/plot_run.py run.h5 [more.h5 ...] --out run.png
"""
import argparse

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("records", nargs="+")
    parser.add_argument("--out", required=True, help="PNG file")
    parser.add_argument("--label", action="append", help="legend label per record (default: file name)")
    args = parser.parse_args()
    fig, (ax_mu, ax_h) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for k, path in enumerate(args.records):
        with h5py.File(path, "r") as f:
            strain = f["observables/strain/value"][:]
            F_p = f["parameters"].attrs["F_p"]
            mu = f["observables/F_tau/value"][:] / F_p
            H = f["observables/H/value"][:]
            s = f["summary"].attrs
            label = args.label[k] if args.label and k < len(args.label) else path
            line, = ax_mu.plot(strain, mu, lw=0.8, label=f"{label}: mu = {s['mu']:.4f} +- {s['mu_stderr']:.4f}")
            start = s["steady_start_strain"]
            ax_mu.hlines(s["mu"], start, strain[-1], colors=line.get_color(), linestyles="--")
            ax_mu.axvline(start, color=line.get_color(), lw=0.5, ls=":")
            ax_h.plot(strain, H, lw=0.8, color=line.get_color())
    ax_mu.set_ylabel("F_tau / F_p")
    ax_mu.legend(fontsize=8)
    ax_h.set_ylabel("H / d")
    ax_h.set_xlabel("shear strain")
    ax_mu.set_title("vibrheo shear cell (dashed: steady-state mean, dotted: MSER cut)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=130)


if __name__ == "__main__":
    main()
