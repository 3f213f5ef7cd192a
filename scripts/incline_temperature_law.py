#!/usr/bin/env python3
"""The vibrated incline's frictionless layers (docs/validation.md, "The vibrated incline") predicted by a law (the
temperature law by default, or any law file), beside the DEM and the table's two predictions.

Usage: incline_temperature_law.py [--validation docs/validation.md] [--law builtin:temperature] [--vibrheo PATH]
                                  [--decay-length ELL] [--label NAME] [--out FILE]

The DEM fluxes and the gated law's predictions are read from the table scripts/incline_study.py wrote into
docs/validation.md (between its `incline:begin` and `incline:end` markers); for every frictionless layer the script
asks `vibrheo predict incline --law LAW` for the same layer (the design's flags, data/incline-sweep.toml; with
--decay-length, the amplitude decaying over ELL above the base) and writes a markdown table: the DEM's flux, each prediction and its error. The numbers are the C++ commands'; this script only
sets them side by side.
"""
import argparse
import re

from vibrheo_json import vibrheo_json, write_text


def dem_rows(path):
    text = open(path).read()
    block = text[text.index("<!-- incline:begin"):text.index("<!-- incline:end")]
    block = block[:block.index("| frictional layer")]  # the frictionless table alone
    rows = []
    for line in block.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 11 or not re.match(r"^\d+ d", cells[0]):
            continue
        height = float(cells[0].split()[0])
        state = (0.0, 0.0) if cells[2] == "0" else tuple(float(x) for x in cells[2].split(","))
        flux = float(cells[3].split()[0])
        se = float(cells[3].split("+-")[1].split()[0])
        uniform = float(cells[6].split()[0])
        decay = None if cells[8].startswith("(no shaking)") else float(cells[8].split()[0])
        rows.append({"label": cells[0], "height": height, "theta": float(cells[1]), "A_tilde": state[0],
                     "Gamma_g": state[1], "flux": flux, "se": se, "uniform": uniform, "decay": decay})
    return rows


def error(q, dem):
    # A layer at rest in the DEM (flux within 2 se of 0) and in the prediction (not flowing) agree.
    if abs(dem["flux"]) < 2.0 * dem["se"] + 1e-3:
        return "both at rest" if abs(q) < 1e-3 else "flows, DEM at rest"
    return f"{100.0 * (q / dem['flux'] - 1.0):+.0f} %"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--validation", default="docs/validation.md")
    ap.add_argument("--law", default="builtin:temperature")
    ap.add_argument("--vibrheo", default="vibrheo")
    ap.add_argument("--decay-length", type=float, default=0.0)
    ap.add_argument("--label", default="temperature law", help="the predicting law's name in the table's header")
    ap.add_argument("--out")
    a = ap.parse_args()
    lines = ["| layer | theta | A~, Gamma_g | DEM flux Q (+- se) | table: base's A everywhere | table: A decaying over 3 d "
             f"| {a.label} Q | error | Theta at the base, at the surface |", "|---|---|---|---|---|---|---|---|---|"]
    for r in dem_rows(a.validation):
        args = ["predict", "incline", "--theta", repr(r["theta"]), "--height", repr(r["height"]), "--E-tilde", "1e4",
                "--en", "0.5", "--law", a.law, "--json"]
        if r["A_tilde"] > 0:
            args += ["--A-tilde", repr(r["A_tilde"]), "--Gamma-g", repr(r["Gamma_g"])]
            if a.decay_length > 0:
                args += ["--decay-length", repr(a.decay_length)]
        p = vibrheo_json(a.vibrheo, args)
        theta = p["profile"].get("Theta")  # a gated law carries no temperature
        state = "0" if r["A_tilde"] == 0 else f"{r['A_tilde']:g}, {r['Gamma_g']:g}"
        decay = "(no shaking)" if r["decay"] is None else f"{r['decay']:.4g} ({error(r['decay'], r)})"
        lines.append(f"| {r['label']} | {r['theta']:g} | {state} | {r['flux']:.4g} +- {r['se']:.2g} | "
                     f"{r['uniform']:.4g} ({error(r['uniform'], r)}) | {decay} | {p['flux']:.4g} | {error(p['flux'], r)} "
                     f"| {f'{theta[0]:.3g}, {theta[-1]:.3g}' if theta else '-'} |")
    write_text("\n".join(lines) + "\n", a.out)


if __name__ == "__main__":
    main()
