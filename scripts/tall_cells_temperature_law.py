#!/usr/bin/env python3
"""The tall cells (docs/validation.md, "Tall cells") predicted by a law (a temperature law, or a gated one), beside
the DEM.

Usage: tall_cells_temperature_law.py PROFILES_JSON --law LAW [--label NAME] [--vibrheo PATH] [--out FILE]

PROFILES_JSON is the tall-cell study's `vibrheo dem profile --json` of every run (data/tall-cells-profiles.json);
LAW a law file (data/reference-temperature-law.json; a gated law sees the base's vibration at every height). For every run it asks `vibrheo predict
shear-cell --law LAW` for the same cell (the run's measured I and H) and writes a markdown table: the DEM's mu with
its bootstrap error, the law's mu, its error in per cent and in standard errors, the lower half's share of the
velocity jump in both. The numbers are the C++ commands'; this script only sets them side by side.
"""
import argparse
import json

from vibrheo_json import vibrheo_json, write_text

STATES = [((0.0, 0.0), "unvibrated"), ((10.0, 30.0), "half-weakened (A2/p 10, Gamma 30)"),
          ((100.0, 64.633040701), "fully weakened (A2/p 100, Gamma 64.6)"),
          ((100.0, 300.0), "near f~ = 1 (A2/p 100, Gamma 300)")]


def state_of(r):
    for (a2p, gamma), label in STATES:
        if abs(r["A2_over_p"] - a2p) <= 1e-6 * max(1.0, a2p) and abs(r["Gamma"] - gamma) <= 1e-6 * max(1.0, gamma):
            return label
    return f"A2/p {r['A2_over_p']:g}, Gamma {r['Gamma']:g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("profiles")
    ap.add_argument("--law", required=True)
    ap.add_argument("--vibrheo", default="vibrheo")
    ap.add_argument("--label", default="temperature law", help="the law's name in the table's header")
    ap.add_argument("--out")
    a = ap.parse_args()
    runs = json.load(open(a.profiles))
    order = {label: k for k, (_, label) in enumerate(STATES)}
    runs.sort(key=lambda r: (order.get(state_of(r), 99), r["H_mean"]))
    lines = [f"| state | H [d] | DEM mu +- se | {a.label}: mu (error) | its lower-half share (DEM) |",
             "|---|---|---|---|---|"]
    for r in runs:
        args = ["predict", "shear-cell", "--law", a.law, "--I", repr(r["I"]), "--p-tilde", repr(r["p_tilde"]),
                "--en", repr(r["e_n"]), "--H", repr(r["H_mean"]), "--json"]
        if r["A_tilde"] > 0:
            args += ["--A-tilde", repr(r["A_tilde"]), "--Gamma", repr(r["Gamma"])]
        p = vibrheo_json(a.vibrheo, args)
        err = p["mu"] / r["mu"] - 1.0
        se = (p["mu"] - r["mu"]) / r["mu_stderr"]
        lines.append(f"| {state_of(r)} | {r['H_mean']:.1f} | {r['mu']:.4f} +- {r['mu_stderr']:.4f} | "
                     f"{p['mu']:.4f} {100 * err:+.0f}% ({se:+.1f} se) | {p['lower_half_share']:.2f} "
                     f"({r['lower_half_share']:.2f}) |")
    write_text("\n".join(lines) + "\n", a.out)


if __name__ == "__main__":
    main()
