#!/usr/bin/env python3
"""The tall-cell study (docs/validation.md, "Tall cells"): the DEM runs of data/tall-cells-sweep.toml against
the FEM's predictions of the same cells, as a table and figures.

Usage: tall_cells_study.py SWEEP_DIR --out DIR [--vibrheo PATH]

For every record in SWEEP_DIR/runs/ it takes what `vibrheo dem profile --json` measures (mu with its bootstrap
error, the gap, the velocity and temperature profiles, the temperature's decay length ell_T) and asks
`vibrheo predict shear-cell` for the same cell (the record's measured I and H) twice: with the base's vibration
at every height (the calibration's assumption), and, where the record resolves a decay, with the amplitude
decaying over 2 ell_T (a wall's agitation puts T ~ (A omega)^2 into the grains next to it, so an amplitude
falls at half the rate of the temperature it makes; docs/validation.md says where this reading rests).
Writes DIR/dem.json, DIR/predictions/*.json, DIR/tall-cells.md (the table) and three PNGs: the wall friction
against H, the velocity profiles and the temperature profiles. The numbers are all the C++ commands'; this
script runs them, sets them side by side and plots. Needs python3-matplotlib.
"""
import argparse
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from vibrheo_json import vibrheo_json  # noqa: E402

STATES = [  # (A2_over_p, Gamma) -> the label the sweep file gives the state
    ((0.0, 0.0), "unvibrated"),
    ((10.0, 30.0), "half-weakened (A2/p 10, Gamma 30)"),
    ((100.0, 64.633040701), "fully weakened (A2/p 100, Gamma 64.6)"),
    ((100.0, 300.0), "near f~ = 1 (A2/p 100, Gamma 300)"),
]


def state_of(r):
    for (a2p, gamma), label in STATES:
        if abs(r["A2_over_p"] - a2p) <= 1e-6 * max(1.0, a2p) and abs(r["Gamma"] - gamma) <= 1e-6 * max(1.0, gamma):
            return label
    return f"A2/p {r['A2_over_p']:.3g}, Gamma {r['Gamma']:.3g}"


def predict(exe, r, decay_length):
    args = ["predict", "shear-cell", "--I", repr(r["I"]), "--p-tilde", repr(r["p_tilde"]), "--en", repr(r["e_n"]),
            "--H", repr(r["H_mean"]), "--json"]
    if r["A_tilde"] > 0:
        args += ["--A-tilde", repr(r["A_tilde"]), "--Gamma", repr(r["Gamma"])]
        if decay_length > 0:
            args += ["--decay-length", repr(decay_length)]
    return vibrheo_json(exe, args)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir")
    ap.add_argument("--out", required=True)
    ap.add_argument("--vibrheo", default="vibrheo")
    a = ap.parse_args()
    records = sorted(glob.glob(os.path.join(a.sweep_dir, "runs", "*.h5")))
    if not records:
        sys.exit(f"error: {a.sweep_dir}: no run records in runs/ (run the sweep first)")
    os.makedirs(os.path.join(a.out, "predictions"), exist_ok=True)
    dem = vibrheo_json(a.vibrheo, ["dem", "profile", "--json"] + records)
    with open(os.path.join(a.out, "dem.json"), "w") as f:
        json.dump(dem, f)

    rows = []
    for r in dem:
        name = os.path.splitext(os.path.basename(r["record"]))[0]
        uniform = predict(a.vibrheo, r, 0.0)
        decay = None
        # The decay length when the temperature does fall away from the wall within the gap (the profile
        # analysis's within_range: a decay shorter than one bin is kept, its length then an upper bound, and the
        # table says so).
        d = r["T_decay"]
        ell_T = d["length"] if d["within_range"] else None
        if r["A_tilde"] > 0 and ell_T:
            decay = predict(a.vibrheo, r, 2.0 * ell_T)
        for kind, p in (("uniform", uniform), ("decay", decay)):
            if p is not None:
                with open(os.path.join(a.out, "predictions", f"{name}-{kind}.json"), "w") as f:
                    json.dump(p, f)
        rows.append({"name": name, "state": state_of(r), "dem": r, "uniform": uniform, "decay": decay,
                     "ell_T": ell_T})
    order = {label: k for k, (_, label) in enumerate(STATES)}
    rows.sort(key=lambda x: (order.get(x["state"], 99), x["dem"]["H_mean"]))

    write_table(rows, os.path.join(a.out, "tall-cells.md"))
    plot_mu(rows, os.path.join(a.out, "tall-cells-mu.png"))
    plot_profiles(rows, os.path.join(a.out, "tall-cells-velocity.png"), "velocity")
    plot_profiles(rows, os.path.join(a.out, "tall-cells-temperature.png"), "temperature")
    print(f"wrote {a.out}/tall-cells.md, dem.json, predictions/ and three PNGs ({len(rows)} runs)")


def cell(p, dem_mu, se):
    """A prediction's mu, its error relative to the DEM's and that error in DEM standard errors."""
    if p is None:
        return "-", "-"
    d = p["mu"] - dem_mu
    return f"{p['mu']:.4f}", f"{d / dem_mu:+.0%} ({d / se:+.1f} se)" if se > 0 else f"{d / dem_mu:+.0%}"


def write_table(rows, path):
    lines = ["| state | grains | H [d] | DEM mu +- se | DEM lower-half share | ell_T [d] | FEM, base vibration "
             "everywhere: mu (error) | FEM, amplitude decaying over 2 ell_T: mu (error) | its lower-half share | "
             "DEM core-h |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for x in rows:
        r = x["dem"]
        mu_u, err_u = cell(x["uniform"], r["mu"], r["mu_stderr"])
        mu_d, err_d = cell(x["decay"], r["mu"], r["mu_stderr"])
        share_d = f"{x['decay']['lower_half_share']:.2f}" if x["decay"] else "-"
        steady = "" if r["steady_state_reached"] else " (no steady state)"
        ell = "-"
        if x["ell_T"]:
            ell = f"{x['ell_T']:.1f}" + ("" if r["T_decay"]["resolved"] else " (< 1 bin)")
        lines.append(f"| {x['state']} | {r['n_particles']} | {r['H_mean']:.1f} | {r['mu']:.4f} +- "
                     f"{r['mu_stderr']:.4f}{steady} | {r['lower_half_share']:.2f} | {ell} | {mu_u} {err_u} | "
                     f"{mu_d} {err_d} | {share_d} | {r['wall_s'] / 3600:.2f} |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def by_state(rows):
    out = {}
    for x in rows:
        out.setdefault(x["state"], []).append(x)
    return out


def plot_mu(rows, path):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for k, (state, xs) in enumerate(by_state(rows).items()):
        c = f"C{k}"
        H = [x["dem"]["H_mean"] for x in xs]
        ax.errorbar(H, [x["dem"]["mu"] for x in xs], yerr=[2 * x["dem"]["mu_stderr"] for x in xs], fmt="o",
                    color=c, capsize=3, label=f"{state}: DEM (2 se)")
        ax.plot(H, [x["uniform"]["mu"] for x in xs], "-", color=c, lw=1)
        dec = [(x["dem"]["H_mean"], x["decay"]["mu"]) for x in xs if x["decay"]]
        if dec:
            ax.plot(*zip(*dec), "s--", color=c, mfc="none", lw=1)
    ax.plot([], [], "k-", lw=1, label="FEM, base vibration at every height")
    ax.plot([], [], "ks--", mfc="none", lw=1, label="FEM, amplitude decaying over 2 ell_T")
    ax.set_xscale("log")
    ax.set_xlabel("H [d]")
    ax.set_ylabel("wall friction mu = <F_tau>/F_p")
    ax.set_title("Tall cells: e_n 0.5, p_tilde 1e-3, I 1e-3")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def plot_profiles(rows, path, what):
    groups = by_state(rows)
    fig, axes = plt.subplots(1, len(groups), figsize=(3.2 * len(groups), 4.2), squeeze=False)
    for ax, (state, xs) in zip(axes[0], groups.items()):
        for k, x in enumerate(xs):
            r, c = x["dem"], f"C{k}"
            p = r["profile"]
            # The gap's bins only (the last bin also counts the grains caged in the top wall's layer).
            keep = [i for i, n in enumerate(p["grains"]) if n > 0 and p["z"][i] <= r["H_mean"]]
            z = [p["z"][i] for i in keep]
            if what == "velocity":
                v = r["v_top"]
                ax.plot([p["vx"][i] / v for i in keep], [zi / r["H_mean"] for zi in z], "-", color=c,
                        label=f"DEM H {r['H_mean']:.0f}")
                if x["decay"]:
                    q = x["decay"]
                    ax.plot([u / q["v_top"] for u in q["profile"]["u"]], [zi / q["H"] for zi in q["profile"]["z"]],
                            "--", color=c, lw=1)
                ax.set_xlabel("v_x / v_top")
                ax.set_ylabel("z / H")
            else:
                ax.semilogy(z, [max(p["T"][i], 1e-12) for i in keep], "-", color=c, label=f"DEM H {r['H_mean']:.0f}")
                ax.set_xlabel("z [d]")
                ax.set_ylabel("T = Theta [p/rho]")
                ax.set_xscale("log")
        ax.set_title(state, fontsize=8)
        ax.legend(fontsize=6)
    if what == "velocity":
        fig.suptitle("Velocity profiles: DEM (solid), FEM with the amplitude decaying over 2 ell_T (dashed)",
                     fontsize=9)
    else:
        fig.suptitle("Granular temperature from the vibrated wall (DEM)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


if __name__ == "__main__":
    main()
