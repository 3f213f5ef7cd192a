#!/usr/bin/env python3
"""The shipped scenes' numbers as one Markdown table, read from what `vibrheo run` wrote (docs/scenarios.md).

Usage: scene_numbers.py NAME=DIR [NAME=DIR ...] [--law LAW_JSON] [--out FILE]

Each DIR is a `vibrheo run` output folder; its summary.json is read (nothing is recomputed). One column per
scene, one row per quantity the docs quote: the law, the depths each framework weakens, the law's draws, the
FEM's slip (surface and bulk, with the draws' 95 % ranges, the creep floor, the base's lowest mu_s/mu_s0, an
unbounded surface skin) and, for a seismic slope, Newmark and Jibson. A quantity a scene does not have is "-".
With --law, a line under the table names the law file's source (the calibration's dataset and its hash).
Written to FILE (atomically) or printed. Only the Python standard library is used.
"""
import argparse
import json
import os
import sys
import tempfile


def g3(x):
    """A number as the docs write it: three significant digits."""
    if x is None:
        return "-"
    if x == 0:
        return "0"
    return f"{x:.3g}"


def metres(x):
    return "-" if x is None else f"{g3(x)} m"


def span(pair, unit=" m"):
    if not pair:
        return "-"
    lo, hi = pair
    return f"{g3(lo)}{unit}" if g3(lo) == g3(hi) else f"{g3(lo)} - {g3(hi)}{unit}"


def ranges(intervals):
    """A framework's weakened depths: "none" or the intervals."""
    if not intervals:
        return "none"
    return ", ".join(span(iv) for iv in intervals)


def rows_for(summary):
    """The quantities of one scene, as (row label, text); the labels are shared by every scene."""
    law = summary.get("law", {})
    weak = summary.get("weakened_depths", {})
    unc = summary.get("uncertainty", {})
    fem = summary.get("fem", {})
    slope = summary.get("slope")
    out = [
        ("law", f"{law.get('label', '-')} (mu_s0 {g3(law.get('mu_s0'))})"),
        ("outside the law's envelope in", ", ".join(sorted(e.split(":")[0] for e in law.get("outside_envelope", [])))
         or "nothing"),
        ("weakens: Dijksman (Gamma > 1)", ranges(weak.get("dijksman"))),
        ("weakens: Melosh", ranges(weak.get("melosh"))),
        ("weakens: the law", ranges(weak.get("vibrheo"))),
    ]
    if unc.get("samples"):
        frac = unc.get("weakened_fraction")
        out.append(("the law's draws: samples, fraction that weaken somewhere",
                    f"{unc['samples']}, {g3(frac)}"))
        out.append(("the draws' weakened top / bottom (95 %)",
                    f"{span(unc.get('top_95'))} / {span(unc.get('bottom_95'))}" if frac else "-"))
    if fem:
        out += [
            ("FEM: converged", "yes" if fem.get("converged") else f"no: {fem.get('diagnosis', '')}"),
            ("FEM: final slip (surface)", metres(fem.get("final_slip"))),
            ("FEM: slip during / after the motion",
             f"{metres(fem.get('slip_during_motion'))} / {metres(fem.get('slip_after_motion'))}"),
            ("FEM: final slip, the draws' 95 %", span(fem.get("final_slip_95"))),
            ("FEM: bulk displacement (mass-weighted median)", metres(fem.get("final_bulk_displacement"))),
            ("FEM: bulk displacement, the draws' 95 %", span(fem.get("final_bulk_displacement_95"))),
            ("FEM: creep floor", metres(fem.get("creep_floor"))),
            ("FEM: lowest mu_s/mu_s0 at the base", g3(fem.get("base_mu_s_ratio_min"))),
            ("FEM: unbounded surface skin", metres(fem.get("unbounded_skin")) if fem.get("unbounded_skin") else "none"),
        ]
    if slope:
        bulk = fem.get("final_bulk_displacement")
        nm = slope.get("newmark_displacement")
        out += [
            ("slope: factor of safety, a_c", f"{g3(slope.get('factor_of_safety'))}, "
             f"{g3(slope.get('critical_acceleration'))} m/s^2"),
            ("slope: Newmark, as given / reversed", f"{metres(nm)} / {metres(slope.get('newmark_displacement_reversed'))}"),
            ("slope: Jibson (2007) median, +-2 sigma",
             f"{metres(slope.get('jibson_median'))}, {span(slope.get('jibson_2sigma'))}"),
            ("slope: FEM bulk / Newmark", f"{bulk / nm:.2f}x" if bulk and nm else "-"),
        ]
    return out


def table(scenes):
    """scenes: [(name, summary)] -> the Markdown table."""
    labels, cells = [], {}
    for name, summary in scenes:
        for label, text in rows_for(summary):
            if label not in cells:
                labels.append(label)
                cells[label] = {}
            cells[label][name] = text
    names = [name for name, _ in scenes]
    lines = ["| quantity | " + " | ".join(f"`{n}`" for n in names) + " |",
             "|---|" + "---|" * len(names)]
    for label in labels:
        lines.append(f"| {label} | " + " | ".join(cells[label].get(n, "-") for n in names) + " |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+", metavar="NAME=DIR")
    ap.add_argument("--law", help="the default law's file (data/reference-law.json), named under the table")
    ap.add_argument("--out", help="write the table here (atomically) instead of printing it")
    a = ap.parse_args()
    scenes = []
    for arg in a.scenes:
        if "=" not in arg:
            sys.exit(f"error: scene argument '{arg}': expected NAME=DIR")
        name, folder = arg.split("=", 1)
        path = os.path.join(folder, "summary.json")
        try:
            with open(path) as f:
                summary = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"error: {path}: {e}")
        if not str(summary.get("format", "")).startswith("vibrheo-scenario-summary"):
            sys.exit(f"error: {path}: not a vibrheo run summary (format {summary.get('format')!r})")
        scenes.append((name, summary))
    text = table(scenes)
    if a.law:
        try:
            with open(a.law) as f:
                source = json.load(f).get("source", "?")
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"error: {a.law}: {e}")
        text += f"\nThe default law: {source}.\n"
    if not a.out:
        sys.stdout.write(text)
        return
    folder = os.path.dirname(os.path.abspath(a.out))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".scene-numbers.")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, a.out)


if __name__ == "__main__":
    main()
