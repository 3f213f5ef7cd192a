#!/usr/bin/env python3
"""The vibrated-incline study (docs/validation.md, "The vibrated incline"): runs the DEM layers of a sweep file
(data/incline-sweep.toml) and sets them against the FEM's predictions of the same layers, as a table and figures.

Usage: incline_study.py SWEEP.toml --out DIR [--vibrheo PATH] [--workers N] [--analyse-only] [--retry-failed]
                        [--decay-length ELL]

Running: every run of the sweep file is one `vibrheo dem run --scene incline ... --out DIR/runs/NAME.json`, with
a checkpoint every [sweep] checkpoint_every time units. A run with a record is done and skipped; one with a
checkpoint is resumed (--resume); one that failed has DIR/runs/NAME.failed.txt (its exit code and message) and
is left alone unless --retry-failed. Exit code 3 (the layer accelerates or fluidises: physics, no steady flow)
is a result and goes into the table as such. Runs go N at a time, each on one thread. Run it again after an
interruption: it picks up where it stopped.

Analysis: `vibrheo dem profile --json` on every record (the temperature's decay length from the base), and for
every frictionless layer that reached a record, `vibrheo predict incline` with the same flags,
twice: the base's vibration at every height, and the amplitude decaying over ELL (default 3 d: twice the
temperature decay length the tall cells measure, docs/validation.md). Writes DIR/dem.json (the records'
summaries), DIR/predictions/NAME.{uniform,decay}.json, DIR/incline.md (the tables) and three PNGs (flux against
theta; DEM and FEM velocity profiles; the frictional layers' profiles). Every number is the C++ commands'; this
script runs them, sets them side by side and plots. Needs python3 (3.11: tomllib) and python3-matplotlib.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import tomllib

from vibrheo_json import vibrheo_json


def fmt_number(x):
    return repr(float(x)) if not float(x).is_integer() else str(int(x)) if abs(x) < 1e15 else repr(float(x))


def expand(sweep):
    """The runs of the sweep file: a list of dicts with name, flags, block label, held_out."""
    base = sweep.get("run", {})
    states = sweep.get("states", {})
    runs = []
    for block in sweep.get("block", []):
        for theta in block["theta"]:
            for state in block["states"]:
                if state not in states:
                    sys.exit(f"error: block '{block['label']}': state '{state}' is not in [states]")
                A, G = states[state]
                flags = dict(base)
                flags.update({"theta": theta, "height": block["height"], "mu-g": block.get("mu-g", 0.0)})
                if A > 0:
                    flags.update({"A-tilde": A, "Gamma-g": G})
                name = f"mu{block.get('mu-g', 0.0):g}_H{block['height']:g}_theta{theta:g}_{state}"
                runs.append({"name": name, "flags": flags, "block": block["label"], "state": state,
                             "held_out": bool(block.get("held_out", False))})
    names = [r["name"] for r in runs]
    if len(set(names)) != len(names):
        sys.exit("error: the sweep file names a run twice")
    return runs


def flag_args(flags):
    args = []
    for k, v in flags.items():
        args += [f"--{k}", fmt_number(v) if isinstance(v, (int, float)) else str(v)]
    return args


def write_atomically(path, text):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def run_one(exe, run, runs_dir, checkpoint_every):
    out = os.path.join(runs_dir, run["name"] + ".json")
    args = [exe, "dem", "run", "--scene", "incline"] + flag_args(run["flags"]) + [
        "--threads", "1", "--out", out, "--checkpoint-every", fmt_number(checkpoint_every)]
    if os.path.exists(out + ".checkpoint"):
        args.append("--resume")
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        write_atomically(os.path.join(runs_dir, run["name"] + ".failed.txt"),
                         f"exit {p.returncode}\n{' '.join(args)}\n{p.stderr.strip()}\n")
    return run["name"], p.returncode


def run_sweep(exe, runs, runs_dir, workers, checkpoint_every, retry_failed):
    todo = []
    for r in runs:
        out = os.path.join(runs_dir, r["name"] + ".json")
        failed = os.path.join(runs_dir, r["name"] + ".failed.txt")
        if os.path.exists(out):
            continue
        if os.path.exists(failed):
            if not retry_failed:
                continue
            os.remove(failed)
        todo.append(r)
    terminal = sys.stderr.isatty()
    if terminal:
        print(f"{len(runs) - len(todo)} of {len(runs)} runs done or failed; running {len(todo)} on {workers} workers",
              file=sys.stderr)
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_one, exe, r, runs_dir, checkpoint_every) for r in todo]
        for k, f in enumerate(concurrent.futures.as_completed(futures)):
            name, rc = f.result()
            if terminal or rc != 0:
                print(f"[{k + 1}/{len(todo)}] {name}: " + ("done" if rc == 0 else f"failed (exit {rc})"),
                      file=sys.stderr)


def predict(exe, run, decay_length):
    args = ["predict", "incline"] + flag_args(run["flags"]) + ["--json"]
    if decay_length > 0 and "A-tilde" in run["flags"]:
        args += ["--decay-length", fmt_number(decay_length)]
    return vibrheo_json(exe, args)


def rel(a, b):
    return (a - b) / b if b != 0 else float("nan")


def analyse(exe, runs, out_dir, decay_length):
    runs_dir = os.path.join(out_dir, "runs")
    pred_dir = os.path.join(out_dir, "predictions")
    os.makedirs(pred_dir, exist_ok=True)
    rows, dem_all = [], {}
    for r in runs:
        record = os.path.join(runs_dir, r["name"] + ".json")
        failed = os.path.join(runs_dir, r["name"] + ".failed.txt")
        row = {"run": r}
        if os.path.exists(record):
            with open(record) as f:
                d = json.load(f)
            d.pop("series", None)
            row["dem"] = dem_all[r["name"]] = d
        elif os.path.exists(failed):
            with open(failed) as f:
                row["failed"] = f.read().splitlines()
        else:
            row["pending"] = True
        if r["flags"].get("mu-g", 0.0) == 0.0:
            for kind, ell in (("uniform", 0.0), ("decay", decay_length)):
                if kind == "decay" and "A-tilde" not in r["flags"]:
                    continue
                p = predict(exe, r, ell)
                write_atomically(os.path.join(pred_dir, f"{r['name']}.{kind}.json"), json.dumps(p) + "\n")
                row[kind] = p
        rows.append(row)
    # The profile analysis of every record (the temperature's decay from the base, the velocity profile's shape).
    records = [os.path.join(runs_dir, r["run"]["name"] + ".json") for r in rows if "dem" in r]
    if records:
        for a in vibrheo_json(exe, ["dem", "profile", "--json"] + records):
            name = os.path.splitext(os.path.basename(a["record"]))[0]
            dem_all[name]["T_inst_decay"] = a["T_inst_decay"]
            dem_all[name]["profile_shape"] = a["profile_shape"]
    write_atomically(os.path.join(out_dir, "dem.json"), json.dumps(dem_all) + "\n")
    return rows


def table(rows, decay_length):
    lines = ["| layer | theta | A~, Gamma_g | DEM flux Q (+- se) | surface u | DEM T decay [d] | FEM Q, base's A "
             f"everywhere | error | FEM Q, A decaying over {decay_length:g} d | error | cost [core-s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        r = row["run"]
        if r["flags"].get("mu-g", 0.0) != 0.0:
            continue
        f = r["flags"]
        shake = f"{f['A-tilde']:g}, {f['Gamma-g']:g}" if "A-tilde" in f else "0"
        layer = f"{f['height']:g} d" + (" (held out)" if r["held_out"] else "")
        if "dem" in row:
            d = row["dem"]
            dem = f"{d['flux']:.4g} +- {d['flux_stderr']:.2g}" + ("" if d["steady_state_reached"] else " (not steady)")
            surf = f"{d['surface_velocity']:.3g}" if d["flowing"] else "at rest"
            cost = f"{d['wall_s'] + d['preparation_wall_s']:.0f}"
            td = d.get("T_inst_decay", {})
            decay = f"{td['length']:.2f}" if td.get("resolved") else "-"
        elif "failed" in row:
            dem, surf, cost, decay = "no steady flow: " + row["failed"][-1][:80], "", "", ""
        else:
            dem, surf, cost, decay = "pending", "", "", ""
        cells = []
        for kind in ("uniform", "decay"):
            p = row.get(kind)
            if p is None:
                cells += ["(no shaking)", ""] if kind == "decay" else ["", ""]
                continue
            q = f"{p['flux']:.4g}" if p["flowing"] else f"{p['flux']:.2g} (at rest)"
            if "dem" in row:
                d = row["dem"]
                if d["flowing"] or p["flowing"]:
                    e = rel(p["flux"], d["flux"])
                    within = abs(p["flux"] - d["flux"]) <= 2 * d["flux_stderr"]
                    err = f"{100 * e:+.0f} %" + (" (within 2 se)" if within else "")
                else:
                    err = "both at rest"
            else:
                err = ""
            cells += [q, err]
        lines.append(f"| {layer} | {f['theta']:g} | {shake} | {dem} | {surf} | {decay} | " + " | ".join(cells) +
                     f" | {cost} |")
    lines += ["", "| frictional layer (mu_g 0.5) | theta | A~, Gamma_g | flux Q (+- se) | surface u | flowing | "
              "profile exponent n | rms, n = 3/2 | rms, n = 1 | base friction / tan theta | cost [core-s] |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        r = row["run"]
        f = r["flags"]
        if f.get("mu-g", 0.0) == 0.0:
            continue
        shake = f"{f['A-tilde']:g}, {f['Gamma-g']:g}" if "A-tilde" in f else "0"
        if "dem" not in row:
            status = "pending" if row.get("pending") else "no steady flow: " + row["failed"][-1][:80]
            lines.append(f"| {f['height']:g} d | {f['theta']:g} | {shake} | {status} | | | | | | | |")
            continue
        d = row["dem"]
        s = d.get("profile_shape", {})
        shape = ([f"{s['exponent']:.2f}", f"{s['rms_relative_bagnold']:.3f}", f"{s['rms_relative_linear']:.3f}"]
                 if "exponent" in s else ["", "", ""])
        lines.append(f"| {f['height']:g} d | {f['theta']:g} | {shake} | {d['flux']:.4g} +- {d['flux_stderr']:.2g} | "
                     f"{d['surface_velocity']:.3g} | {'yes' if d['flowing'] else 'no'} | " + " | ".join(shape) +
                     f" | {d['base_friction'] / d['tan_theta']:.3f} | {d['wall_s'] + d['preparation_wall_s']:.0f} |")
    return "\n".join(lines) + "\n"


def plots(rows, out_dir, decay_length):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # 1. Flux against theta, per layer height and state: DEM with error bars, the FEM's two predictions.
    groups = {}
    for row in rows:
        f = row["run"]["flags"]
        if f.get("mu-g", 0.0) != 0.0:
            continue
        groups.setdefault((f["height"], row["run"]["state"]), []).append(row)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = {"unvibrated": "k", "weak": "tab:blue", "strong": "tab:red"}
    for (h, state), rs in sorted(groups.items()):
        c = colours.get(state, "tab:green")
        mk = "o" if h <= 20 else "s"
        dem = [(r["run"]["flags"]["theta"], r["dem"]) for r in rs if "dem" in r]
        if dem:
            ax.errorbar([t for t, _ in dem], [max(d["flux"], 1e-3) for _, d in dem],
                        yerr=[d["flux_stderr"] for _, d in dem], fmt=mk, color=c, label=f"DEM {h:g} d, {state}")
        for kind, ls in (("uniform", "-"), ("decay", "--")):
            pr = [(r["run"]["flags"]["theta"], r[kind]) for r in rs if kind in r]
            if pr:
                ax.plot([t for t, _ in pr], [max(p["flux"], 1e-3) for _, p in pr], ls, color=c, alpha=0.6,
                        label=(f"FEM {h:g} d, {state}, " + ("A everywhere" if kind == "uniform"
                                                             else f"A decaying over {decay_length:g} d")))
    ax.set_yscale("log")
    ax.set_xlabel("theta [deg]")
    ax.set_ylabel("flux Q [d sqrt(g d)]")
    ax.set_title("Frictionless layers on a vibrated incline: DEM and FEM")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "incline-flux.png"), dpi=130)
    plt.close(fig)

    # 2. Velocity profiles of the frictionless layers: DEM bins, FEM curves.
    shown = [r for r in rows if r["run"]["flags"].get("mu-g", 0.0) == 0.0 and "dem" in r]
    if shown:
        n = len(shown)
        cols = min(3, n)
        nrows = (n + cols - 1) // cols
        fig, axes = plt.subplots(nrows, cols, figsize=(3.2 * cols, 2.8 * nrows), squeeze=False)
        for ax, r in zip(axes.flat, shown):
            d = r["dem"]
            z, u = d["profile"]["z"], d["profile"]["vx"]
            keep = [k for k in range(len(z)) if z[k] <= d["H_mean"] + 1]
            ax.plot([u[k] for k in keep], [z[k] for k in keep], "o", ms=3, color="k", label="DEM")
            for kind, ls in (("uniform", "-"), ("decay", "--")):
                if kind in r:
                    ax.plot(r[kind]["profile"]["u"], r[kind]["profile"]["z"], ls, label=f"FEM {kind}")
            f = r["run"]["flags"]
            ax.set_title(f"{f['height']:g} d, {f['theta']:g} deg, {r['run']['state']}", fontsize=8)
            ax.set_xlabel("u [sqrt(g d)]", fontsize=7)
            ax.set_ylabel("z [d]", fontsize=7)
            ax.tick_params(labelsize=6)
        for ax in list(axes.flat)[n:]:
            ax.axis("off")
        # The legend on the panel that shows every curve.
        full = next((ax for ax in axes.flat if len(ax.get_lines()) == 3), axes.flat[0])
        full.legend(["DEM", "FEM, base's A everywhere", f"FEM, A decaying over {decay_length:g} d"], fontsize=6)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "incline-profiles.png"), dpi=130)
        plt.close(fig)

    # 3. The frictional layers: profiles scaled by their surface velocity, with Bagnold's shape.
    fr = [r for r in rows if r["run"]["flags"].get("mu-g", 0.0) != 0.0 and "dem" in r]
    if fr:
        fig, ax = plt.subplots(figsize=(5, 4))
        for r in fr:
            d = r["dem"]
            h = d["H_mean"]
            z, u = d["profile"]["z"], d["profile"]["vx"]
            keep = [k for k in range(len(z)) if z[k] <= h]
            us = d["surface_velocity"] if d["flowing"] else 1.0
            f = r["run"]["flags"]
            line, = ax.plot([u[k] / us for k in keep], [z[k] / h for k in keep], "o", ms=3,
                            label=f"{f['theta']:g} deg, {r['run']['state']}" + ("" if d["flowing"] else " (at rest)"))
            shape = d.get("profile_shape") or {}
            if d["flowing"] and shape.get("u_bagnold"):  # the C++ fit u_0 + a [h^1.5 - (h - z)^1.5]
                ax.plot([v / us for v in shape["u_bagnold"]], [zk / h for zk in shape["z"]], "--", color=line.get_color(),
                        lw=1)
        ax.plot([], [], "k--", lw=1, label="Bagnold's 3/2 profile, fitted (vibrheo dem profile)")
        ax.set_xlabel("u / u_surface")
        ax.set_ylabel("z / h")
        ax.set_title("Frictional layers (mu_g 0.5), 20 d")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "incline-frictional.png"), dpi=130)
        plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep")
    ap.add_argument("--out", required=True)
    ap.add_argument("--vibrheo", default="vibrheo")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--analyse-only", action="store_true")
    ap.add_argument("--retry-failed", action="store_true")
    ap.add_argument("--decay-length", type=float, default=3.0)
    a = ap.parse_args()
    try:
        with open(a.sweep, "rb") as f:
            sweep = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        sys.exit(f"error: {a.sweep}: {e}")
    runs = expand(sweep)
    runs_dir = os.path.join(a.out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    settings = sweep.get("sweep", {})
    if not a.analyse_only:
        run_sweep(a.vibrheo, runs, runs_dir, a.workers or int(settings.get("workers", 2)),
                  float(settings.get("checkpoint_every", 100)), a.retry_failed)
    rows = analyse(a.vibrheo, runs, a.out, a.decay_length)
    write_atomically(os.path.join(a.out, "incline.md"), table(rows, a.decay_length))
    plots(rows, a.out, a.decay_length)
    done = sum(1 for r in rows if "dem" in r)
    print(f"{done} of {len(rows)} runs have records; table: {os.path.join(a.out, 'incline.md')}")


if __name__ == "__main__":
    main()
