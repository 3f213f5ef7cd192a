#!/usr/bin/python3
"""ctest: scripts/plot_calibration.py draws all seven calibration figures from synthetic datasets.

    tests/calibration/plot_calibration_test.py --script scripts/plot_calibration.py --work DIR [--vibrheo EXE]

Writes, in the layout of `vibrheo dataset build` (docs/calibration.md), a dataset drawn from the "paper figures"
law with noise on the reference sweep's design, fits it with `vibrheo fit --json` when --vibrheo is given, and
runs the script on it (with the fit), on a partial dataset (one e_n, scans of one point, no series, no fit),
on one with unvibrated runs only, and on a missing, a corrupt and a foreign file. Every PNG must be written and
non-empty; bad inputs must fail with a message naming the file. Exit code 77 (skipped) when python3 lacks
numpy, h5py or matplotlib.
"""
import argparse
import importlib.util
import json
import math
import os
import subprocess
import sys

sys.dont_write_bytecode = True
try:
    import h5py
    import matplotlib  # noqa: F401
    import numpy as np
except ImportError as e:
    print(f"skipped: {sys.executable} lacks a module the figures need ({e})")
    sys.exit(77)

FIGURES = ("1-strain", "2-mu-of-I", "3-mu-vs-Gamma", "4-mu-min", "5-A-star", "6-collapse", "7-phase-diagram")
DOUBLE_COLUMNS = ("I_target", "p_tilde", "e_n", "A_tilde", "Gamma", "f_tilde", "A2_over_p", "mu_g", "L", "strain",
                  "steps_per_collision", "mu", "mu_stderr", "I", "H_mean", "coordination", "F_normal_over_F_p",
                  "steady_start_strain", "particle_steps", "wall_s", "preparation_wall_s")
INT_COLUMNS = ("n_particles", "seed", "steps", "particles_total", "steady_state_reached")
TEXT_COLUMNS = ("name", "record", "labels", "code_version", "vibration_input")
failures = []


def check(cond, what):
    print(("ok: " if cond else "FAILED: ") + what)
    if not cond:
        failures.append(what)


def load_script(path):
    spec = importlib.util.spec_from_file_location("plot_calibration", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def synthetic_rows(pc, rng, vibrheo):
    """The reference sweep's design (data/reference-sweep.toml), mu from the built-in "paper figures" law as the
    library evaluates it (`vibrheo law --eval`: mu_s0 0.12, rate part 0.5 I^0.5) plus noise."""
    law = pc.Law(vibrheo, "builtin:paper-figures")
    rows = []

    def add(I, p, en, A=0.0, Gamma=0.0, f=0.0, given="none"):
        se = 0.003
        mu = 0.5 * math.sqrt(I) + rng.normal(0, se)  # the rate part and the noise; mu_s0 w below
        tag = "A0" if A == 0 else f"A{A:.3g}_" + (f"G{Gamma:.3g}" if given == "Gamma" else f"F{f:.3g}")
        rows.append({"name": f"en{en:.3g}_p{p:.3g}_I{I:.3g}_{tag}_s1_{len(rows):012x}", "vibration_input": given,
                     "I_target": I, "I": I * (1 + rng.normal(0, 0.01)), "p_tilde": p, "e_n": en, "A_tilde": A,
                     "Gamma": Gamma, "f_tilde": f, "A2_over_p": A * A / p if A > 0 else 0.0, "mu": mu,
                     "mu_stderr": se * (1 + 0.2 * rng.random())})

    for I in (1e-3, 3.16e-3, 1e-2, 3.16e-2, 1e-1):
        add(I, 1e-3, 0.5)
    for en in (0.2, 0.5, 0.8):
        for p in (1e-4, 1e-3, 1e-2):
            if not (en == 0.5 and p == 1e-3):
                add(1e-3, p, en)
            for X in np.logspace(-2, 3, 6):
                X = float(f"{X:.12g}")
                A = float(f"{math.sqrt(X * p):.12g}")
                for G in np.logspace(math.log10(30), math.log10(300), 4):
                    G = float(f"{G:.12g}")  # as the sweep rounds its ranges: Gamma = 30 stays in [30, 300]
                    add(1e-3, p, en, A, G, math.sqrt(G * p / A), "Gamma")
                for f in (0.5, 2.0):
                    add(1e-3, p, en, A, f * f * A / p, f, "f_tilde")
    rows = [r for r in rows if r["f_tilde"] <= 10.0]
    mu_s = law.evaluate(**{k: np.array([r[k] for r in rows]) for k in ("Gamma", "f_tilde", "A_tilde", "p_tilde", "e_n")})["mu_s"]
    for r, m in zip(rows, mu_s):
        r["mu"] += float(m)
    return rows


def write_dataset(path, rows, series=True, rng=None):
    """The HDF5 layout of `vibrheo dataset build` (calibration/src/dataset.cpp), in HDF5's 1.8 file format (the
    readers refuse the original format, h5py's default: docs/reliability.md)."""
    rows = sorted(rows, key=lambda r: r["name"])
    with h5py.File(path, "w", libver=("v108", "v108")) as f:
        f.attrs["format"] = np.bytes_("vibrheo-dataset-1")
        f.attrs["creator"] = np.bytes_("plot_calibration_test.py")
        f.attrs["code_version"] = np.bytes_("test")
        f.attrs["source"] = np.bytes_("synthetic")
        f.attrs["n_rows"] = np.int64(len(rows))
        f.attrs["units"] = np.bytes_("d = rho = p = 1 (mean diameter, grain density, confining pressure)")
        t = f.create_group("table")
        defaults = {"mu_g": 0.0, "L": 7.07, "strain": 2.0, "steps_per_collision": 25.0, "H_mean": 20.0,
                    "coordination": 4.0, "F_normal_over_F_p": 1.0, "steady_start_strain": 0.3, "particle_steps": 1e9,
                    "wall_s": 60.0, "preparation_wall_s": 2.0, "n_particles": 1000, "seed": 1, "steps": 10 ** 6,
                    "particles_total": 1200, "steady_state_reached": 1, "labels": "synthetic", "code_version": "test"}
        for c in DOUBLE_COLUMNS:
            t.create_dataset(c, data=np.array([float(r.get(c, defaults.get(c, 0.0))) for r in rows]))
        for c in INT_COLUMNS:
            t.create_dataset(c, data=np.array([int(r.get(c, defaults[c])) for r in rows], dtype=np.int64))
        for c in TEXT_COLUMNS:
            t.create_dataset(c, data=np.array([str(r.get(c, defaults.get(c, r["name"] + ".h5" if c == "record" else "")))
                                               .encode() for r in rows]))
        if series:
            s = f.create_group("series")
            strain = np.linspace(0.01, 2.0, 200)
            for r in rows:
                g = s.create_group(r["name"])
                g.create_dataset("strain", data=strain)
                g.create_dataset("mu", data=r["mu"] * (1 - np.exp(-strain / 0.05)) + rng.normal(0, 0.02, len(strain)))


def run_script(script, out_dir, *extra):
    if os.path.isdir(out_dir):  # no PNG of an earlier run may pass for this one's
        for f in os.listdir(out_dir):
            if f.endswith(".png"):
                os.remove(os.path.join(out_dir, f))
    return subprocess.run([sys.executable, script, *extra, "--out-dir", out_dir], capture_output=True, text=True)


def check_figures(p, out_dir, what):
    check(p.returncode == 0, f"{what}: exit code 0 (got {p.returncode}; stderr: {p.stderr.strip()[-2000:]})")
    listed = p.stdout.split()
    for stem in FIGURES:
        path = os.path.join(out_dir, f"calibration-{stem}.png")
        ok = os.path.isfile(path) and os.path.getsize(path) > 1000
        if ok:
            with open(path, "rb") as f:
                ok = f.read(8) == b"\x89PNG\r\n\x1a\n"
        check(ok, f"{what}: {os.path.basename(path)} written, a non-empty PNG")
        check(path in listed, f"{what}: {os.path.basename(path)} listed on stdout")


def bad_fit_path(work):
    path = os.path.join(work, "bad-fit-compare.json")
    with open(path, "w") as f:
        f.write("{ not json")
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--script", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--vibrheo", required=True, help="the vibrheo executable: it evaluates the law and fits")
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    if not os.access(args.vibrheo, os.X_OK):
        print(f"FAILED: {args.vibrheo} is an executable (build the vibrheo target first)")
        return 1
    os.environ["VIBRHEO"] = args.vibrheo  # the script evaluates the law with it
    pc = load_script(args.script)
    rng = np.random.default_rng(7)
    rows = synthetic_rows(pc, rng, args.vibrheo)

    # The full design, fitted by vibrheo when it is there.
    full = os.path.join(args.work, "full.h5")
    write_dataset(full, rows, rng=rng)
    fit_args = []
    if args.vibrheo and not os.access(args.vibrheo, os.X_OK):
        check(False, f"{args.vibrheo} is an executable (build the vibrheo target first)")
    elif args.vibrheo:
        law = os.path.join(args.work, "law.json")
        p = subprocess.run([args.vibrheo, "fit", full, "--out", law, "--json"], capture_output=True, text=True)
        check(p.returncode == 0, f"vibrheo fit of the synthetic dataset (stderr: {p.stderr.strip()})")
        if p.returncode == 0:
            fit = os.path.join(args.work, "fit.json")
            with open(fit, "w") as f:
                f.write(p.stdout)
            j = json.loads(p.stdout)
            check(any(s.get("identifiable") for s in j.get("sigmoids", [])), "the fit has identifiable sigmoids")
            fit_args = ["--fit", fit]
    else:
        print("note: no --vibrheo: the figures are drawn without a fit")
    out = os.path.join(args.work, "full")
    check_figures(run_script(args.script, out, full, *fit_args), out, "full dataset" + (", --fit" if fit_args else ""))
    if fit_args:
        # The script draws the fit's numbers, computing none: its scan minima are the fit's `minima` (the same
        # runs, mu_min, normaliser, opening and sigmoid read through the gates), its ratios mu_s/mu_s0 those of the
        # fit's `runs`.
        j = json.load(open(fit_args[1]))
        data = pc.Dataset(full)
        an = pc.Analysis(data, pc.Fit(fit_args[1], data, args.vibrheo), argparse.Namespace(mu_s0=None))
        check(len(an.minima) == len(j["minima"]) > 0, f"the script's scan minima are the fit's ({len(an.minima)})")
        by_run = {m["run"]: m for m in j["minima"]}
        check(all(data.name[m["i"]] in by_run and m["mu_min"] == by_run[data.name[m["i"]]]["mu_min"]
                  and m["ref"] == by_run[data.name[m["i"]]]["mu_s0"] and m["open"] == by_run[data.name[m["i"]]]["open"]
                  and m["S"] == by_run[data.name[m["i"]]]["S_read"] for m in an.minima),
              "each drawn minimum is the fit's: run, mu_min, mu_s0, G F and S")
        check(any(m["open"] < 0.99 for m in an.minima), "some minima are read through gates that are not fully open")
        runs = {r["name"]: r for r in j["runs"]}
        check(all(math.isclose(an.ratio[i], runs[data.name[i]]["mu_s"] / runs[data.name[i]]["mu_s0"])
                  for i in range(data.n)), "each drawn ratio is the fit's mu_s/mu_s0")
        # The fit's numbers are physics that can fail: the synthetic runs come from the paper-figures law, so the
        # sigmoid read from each open minimum is that law's S at the scan's state, within the noise.
        truth = pc.Law(args.vibrheo, "builtin:paper-figures")
        ok = [m for m in an.minima if m["S"] is not None and m["open"] > 0.5]
        S_true = truth.evaluate(Gamma=[m["Gamma"] for m in ok], f_tilde=[m["f"] for m in ok], A_tilde=[m["A"] for m in ok],
                                p_tilde=[m["p"] for m in ok], e_n=[m["en"] for m in ok])["S"]
        worst = max(abs(m["S"] - t) / m["S_se"] for m, t in zip(ok, S_true))
        check(len(ok) >= 10 and worst < 5.0, f"the fit's S read through the gates is the true law's within 5 se "
              f"({len(ok)} minima, worst {worst:.2f} se)")
        # A fit written before the figures' numbers: refused, naming the file and what is missing.
        old = os.path.join(args.work, "fit-old.json")
        with open(old, "w") as f:
            json.dump({k: v for k, v in j.items() if k not in ("runs", "minima", "stage_b")}, f)
        p = run_script(args.script, os.path.join(args.work, "full-old-fit"), full, "--fit", old)
        check(p.returncode == 2 and "fit-old.json" in p.stderr and "minima" in p.stderr and "Traceback" not in p.stderr,
              f"a fit without minima is refused, naming the file (got {p.returncode}: {p.stderr.strip()[-300:]})")

        # scripts/compare_with_paper.py: one beta row per e_n with the fit's value, the paper's beside it.
        compare = os.path.join(os.path.dirname(args.script), "compare_with_paper.py")
        table_path = os.path.join(args.work, "compare.md")
        p = subprocess.run([sys.executable, compare, fit_args[1], "--dataset", full, "--out", table_path],
                           capture_output=True, text=True)
        check(p.returncode == 0, f"compare_with_paper.py runs (stderr: {p.stderr.strip()[-2000:]})")
        table_text = open(table_path).read() if os.path.exists(table_path) else ""
        for e in j["by_en"]:
            beta_row = [l for l in table_text.splitlines() if l.startswith(f"| beta | {e['en']:g} |")]
            check(len(beta_row) == 1 and f"{e['beta']:.3g}" in beta_row[0],
                  f"compare_with_paper.py: the beta row of e_n = {e['en']:g} shows the fitted {e['beta']:.3g}")
        check("0.76 +- 0.09" in table_text and "0.90 +- 0.02" in table_text, "compare_with_paper.py: the paper's betas")
        # The local betas between adjacent pressures: the synthetic law is one power law per e_n, so each
        # slope's interval holds that e_n's true beta.
        true_beta = {0.2: 0.76, 0.5: 0.92, 0.8: 0.90}
        local = [l for l in table_text.splitlines() if l.startswith("| beta between p_tilde = ")]
        check(len(local) >= 3, f"compare_with_paper.py: local beta rows ({len(local)})")
        for l in local:
            cells = [c.strip() for c in l.strip("|").split("|")]
            en, value = float(cells[1]), cells[2]
            lo, hi = (float(x) for x in value[value.index("[") + 1:value.index("]")].split(","))
            check(lo <= true_beta[en] <= hi, f"compare_with_paper.py: local beta of e_n {en:g}: {value} holds {true_beta[en]}")
        # The side-by-side table of two laws: the fitted one against the paper-figures law.
        pf = os.path.join(args.work, "paper-figures.json")
        p = subprocess.run([args.vibrheo, "law", "--law", "builtin:paper-figures", "--out", pf], capture_output=True, text=True)
        check(p.returncode == 0, f"vibrheo law --law builtin:paper-figures --out (stderr: {p.stderr.strip()})")
        p = subprocess.run([sys.executable, compare, fit_args[1], "--law", law, "--against-law", pf],
                           capture_output=True, text=True)
        fitted = json.load(open(law))
        mu_row = [l for l in p.stdout.splitlines() if l.startswith("| mu_s0 |")]
        check(p.returncode == 0 and len(mu_row) == 1 and f"{fitted['mu_s0']:.3g}" in mu_row[0] and "| 0.12 |" in mu_row[0],
              f"compare_with_paper.py --law --against-law: the mu_s0 row sets the two laws side by side ({mu_row})")
        check(all(f"| beta, e_n = {e['en']:g} |" in p.stdout for e in j["by_en"]),
              "compare_with_paper.py --law --against-law: a beta row per e_n")
        p = subprocess.run([sys.executable, compare, fit_args[1], "--law", law], capture_output=True, text=True)
        check(p.returncode != 0 and "go together" in p.stderr, "--law without --against-law is refused")
        p = subprocess.run([sys.executable, compare, bad_fit_path(args.work)], capture_output=True, text=True)
        check(p.returncode != 0 and "bad-fit-compare.json" in p.stderr and "Traceback" not in p.stderr,
              "compare_with_paper.py refuses a file that is not a fit, naming it")

    # A partial dataset: one e_n, two pressures, a scan cut to one point, a scan with no point in the window.
    part = [r for r in rows if r["e_n"] == 0.2 and r["p_tilde"] in (1e-4, 1e-2)]
    part = [r for r in part if not (r["A_tilde"] > 0 and r["p_tilde"] == 1e-2 and r["A2_over_p"] < 1.0 and
                                    r["vibration_input"] == "f_tilde")]
    single = [r for r in part if r["A_tilde"] > 0 and r["p_tilde"] == 1e-4 and abs(r["A2_over_p"] - 1.0) < 1e-9]
    part = [r for r in part if r not in single[1:]]
    partial = os.path.join(args.work, "partial.h5")
    write_dataset(partial, part, series=False)
    out = os.path.join(args.work, "partial")
    law_args = ["--law", os.path.join(args.work, "law.json")] if fit_args else []
    check_figures(run_script(args.script, out, partial, "--mu-s0", "0.12", *law_args), out,
                  "partial dataset without series, no fit, --mu-s0" + (", --law" if law_args else ""))

    # Unvibrated runs only, three of them (no mu(I) fit possible).
    only = os.path.join(args.work, "unvibrated.h5")
    write_dataset(only, [r for r in rows if r["vibration_input"] == "none"][:3], rng=rng)
    out = os.path.join(args.work, "unvibrated")
    check_figures(run_script(args.script, out, only), out, "unvibrated runs only")

    # Bad inputs: a clear message naming the file, a non-zero exit code.
    missing = os.path.join(args.work, "no-such.h5")
    corrupt = os.path.join(args.work, "corrupt.h5")
    with open(corrupt, "wb") as f:
        f.write(b"\x89HDF\r\n\x1a\n" + b"not really" * 50)
    foreign = os.path.join(args.work, "foreign.h5")
    with h5py.File(foreign, "w") as f:
        f.create_dataset("x", data=np.arange(3))
    bad_fit = os.path.join(args.work, "bad-fit.json")
    with open(bad_fit, "w") as f:
        f.write("{ not json")
    for what, extra, name in (("missing dataset", [missing], missing), ("corrupt dataset", [corrupt], corrupt),
                              ("not a vibrheo dataset", [foreign], foreign),
                              ("unreadable fit file", [full, "--fit", bad_fit], bad_fit)):
        p = run_script(args.script, os.path.join(args.work, "bad"), *extra)
        check(p.returncode == 2 and name in p.stderr and "Traceback" not in p.stderr,
              f"{what}: exit code 2 and a message naming {os.path.basename(name)} (got {p.returncode}: {p.stderr.strip()})")

    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
