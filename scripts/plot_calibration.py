#!/usr/bin/python3
"""The calibration figures (the paper's Figs. 1b, 1c, 2 - 4) from a dataset written by `vibrheo dataset build`,
with the fitted curves when the output of `vibrheo fit ... --json` is given:

    scripts/plot_calibration.py DATASET.h5 [--fit FIT.json] [--law LAW.json] [--out-dir docs/figures]
                                [--prefix calibration-] [--runs NAME ...] [--mu-s0 X]

  1-strain         F_tau/F_p against strain of representative runs (unvibrated, intermediate and lowest
                   mu/mu_s0 among the vibrated), from /series
  2-mu-of-I        mu(I) of the unvibrated runs, with the fitted power law and JFP curves
  3-mu-vs-Gamma    mu_s/mu_s0 against Gamma and against f_tilde, one line per Gamma scan (fixed A_tilde),
                   one row of panels per e_n
  4-mu-min         mu_min of each Gamma scan against A_tilde^2 per (p_tilde, e_n), with the fit's sigmoids
  5-A-star         (A_tilde*)^2 against p_tilde per e_n, with the power laws C p_tilde^beta
  6-collapse       mu_min/mu_s0 against A_tilde^2/p_tilde, all (p_tilde, e_n), with the sigmoids
  7-phase-diagram  the runs in (Gamma, A_tilde^2/p_tilde), coloured by mu_s/mu_s0, with Gamma = 1 (Dijksman),
                   Melosh's (A_tilde Gamma/p_tilde)^(1/2) = 1 per p_tilde and the law's threshold

Every number drawn that is not a column of the dataset is the fit's (`vibrheo fit --json`, which writes what the
figures need: calibration/fit_figures.hpp): each run's mu_s = mu - rate part and the stage-(b) normaliser mu_s0 of
its (p_tilde, e_n, I) (`runs`), each Gamma scan's mu_min with its gates' opening G F, the sigmoid read through them
and the fitted model (`minima`, `stage_b`), and the curves of the mu(I) fits, the sigmoids and C p_tilde^beta.
The script computes none of them. --mu-s0 X normalises by X instead (mu itself without a fit). Without --fit the
figures show the dataset's own columns and say what a fit would add. The law drawn in figures 5 - 7 is --law's (a
law file, e.g. the one `vibrheo fit --out` wrote, or builtin:calibrated), else the law file the fit wrote (its
`law_file`); it is evaluated by `vibrheo law --eval` (--vibrheo, default $VIBRHEO or build/app/vibrheo), so every
law form is drawn as the library computes it, with Melosh's ratio beside it.
Every figure is written even when its data are missing (it then says so, and so does stderr).
Exit code 2: the dataset or the fit file cannot be read; 1: a figure failed.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import traceback

import numpy as np

try:
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    from matplotlib.colors import ListedColormap, LogNorm, Normalize  # noqa: E402
    from matplotlib.lines import Line2D  # noqa: E402
except ImportError as e:  # pragma: no cover
    sys.exit(f"error: plot_calibration.py needs numpy, h5py and matplotlib ({e}); "
             "on Debian: apt install python3-h5py python3-matplotlib")

DATASET_FORMATS = ("vibrheo-dataset-1", "vibrheo-dataset-2")  # format 2 adds columns this script does not read
REQUIRED_COLUMNS = ("name", "vibration_input", "p_tilde", "e_n", "A_tilde", "Gamma", "f_tilde", "mu", "mu_stderr")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
LINESTYLES = ("-", "--", ":", "-.")


class InputError(Exception):
    pass


def note(msg):
    print(f"plot_calibration: {msg}", file=sys.stderr)


def fmt(x, digits=3):
    return f"{x:.{digits}g}"


def text_column(values):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in values]


# ---------------------------------------------------------------------------------------------- the dataset
class Dataset:
    """The table's columns as numpy arrays (one entry per run) and the decimated series."""

    def __init__(self, path):
        self.path = path
        if not os.path.exists(path):
            raise InputError(f"{path}: no such file")
        if not os.path.isfile(path):
            raise InputError(f"{path}: not a file")
        try:
            f = h5py.File(path, "r")
        except OSError as e:
            raise InputError(f"{path}: cannot read it as HDF5 ({str(e).splitlines()[0]})")
        with f:
            fmt_attr = f.attrs.get("format")
            if isinstance(fmt_attr, bytes):
                fmt_attr = fmt_attr.decode()
            if fmt_attr not in DATASET_FORMATS:
                raise InputError(f"{path}: not a vibrheo dataset (format attribute {fmt_attr!r}; allowed: "
                                 f"{', '.join(DATASET_FORMATS)})")
            if "table" not in f:
                raise InputError(f"{path}: no /table group")
            t = f["table"]
            missing = [c for c in REQUIRED_COLUMNS if c not in t]
            if missing:
                raise InputError(f"{path}: /table lacks the column(s) {', '.join(missing)}")
            try:
                n = len(t["mu"])
                if n == 0:
                    raise InputError(f"{path}: the dataset has no rows")
                cols = {}
                for c in t:
                    if not isinstance(t[c], h5py.Dataset) or t[c].ndim != 1:
                        continue
                    v = t[c][:]
                    if len(v) != n:
                        raise InputError(f"{path}: /table/{c} has {len(v)} rows, /table/mu {n}")
                    cols[c] = text_column(v) if v.dtype.kind in "SOU" else np.asarray(v, dtype=float)
                for c in REQUIRED_COLUMNS:
                    if not isinstance(t[c], h5py.Dataset) or c not in cols:
                        raise InputError(f"{path}: /table/{c} is not a 1D dataset")
                self.series = {}
                if "series" in f:
                    for name, g in f["series"].items():
                        if isinstance(g, h5py.Group) and "strain" in g and "mu" in g:
                            s, m = np.asarray(g["strain"][:], float), np.asarray(g["mu"][:], float)
                            if len(s) == len(m) and len(s) > 0:
                                self.series[name] = (s, m)
            except (OSError, KeyError, ValueError, TypeError) as e:
                raise InputError(f"{path}: cannot read the table ({e})")
        for c in ("name", "vibration_input"):
            if isinstance(cols[c], np.ndarray):
                raise InputError(f"{path}: /table/{c} is not a string column")
        for c in REQUIRED_COLUMNS[2:]:
            if not isinstance(cols[c], np.ndarray):
                raise InputError(f"{path}: /table/{c} is not a numeric column")
        keep = np.ones(n, dtype=bool)
        for c in REQUIRED_COLUMNS[2:]:
            keep &= np.isfinite(cols[c])
        if not keep.all():
            bad = [cols["name"][i] for i in np.nonzero(~keep)[0]]
            note(f"{path}: {len(bad)} row(s) with a non-finite value left out: {', '.join(bad[:5])}"
                 + (" ..." if len(bad) > 5 else ""))
        idx = np.nonzero(keep)[0]
        if not len(idx):
            raise InputError(f"{path}: no row has finite values")
        self.n = len(idx)
        self.name = [cols["name"][i] for i in idx]
        self.vibration_input = [cols["vibration_input"][i] for i in idx]
        for c in ("p_tilde", "e_n", "A_tilde", "Gamma", "f_tilde", "mu", "mu_stderr"):
            setattr(self, c, cols[c][idx])
        zeros = np.zeros(self.n)
        self.I_target = cols["I_target"][idx] if isinstance(cols.get("I_target"), np.ndarray) else zeros
        I_meas = cols["I"][idx] if isinstance(cols.get("I"), np.ndarray) else zeros
        # The fit's inertial_number(): the measured I when there is one, else the target.
        self.I = np.where(np.isfinite(I_meas) & (I_meas > 0), I_meas, self.I_target)
        with np.errstate(divide="ignore", invalid="ignore"):
            X = self.A_tilde ** 2 / self.p_tilde
        if isinstance(cols.get("A2_over_p"), np.ndarray):
            given = cols["A2_over_p"][idx]
            X = np.where(np.isfinite(given) & (given > 0), given, X)
        self.A2_over_p = X
        self.steady_start = (cols["steady_start_strain"][idx] if isinstance(cols.get("steady_start_strain"), np.ndarray)
                             else np.full(self.n, np.nan))
        # The fit's is_unvibrated().
        self.unvibrated = np.array([v == "none" for v in self.vibration_input], dtype=bool) | (
            (self.Gamma <= 0) & (self.A_tilde <= 0))
        self.vibrated = ~self.unvibrated & (self.A_tilde > 0) & (self.p_tilde > 0)


# ------------------------------------------------------------------------------------------- the fit output
def curve(c, x, y):
    """(x, y) arrays of a curve the fit wrote ({x: [...], y: [...]}), or None."""
    if not isinstance(c, dict) or not isinstance(c.get(x), list) or not isinstance(c.get(y), list) or not c[x]:
        return None
    return np.asarray(c[x], dtype=float), np.asarray(c[y], dtype=float)


class Fit:
    """What the figures need from `vibrheo fit --json` (every key optional)."""

    def __init__(self, path, data, vibrheo):
        self.path = path
        self.raw = {}
        self.law = None
        if path is None:
            return
        try:
            with open(path) as f:
                self.raw = json.load(f)
        except OSError as e:
            raise InputError(f"{path}: cannot read it ({e.strerror})")
        except ValueError as e:
            raise InputError(f"{path}: not JSON ({e})")
        if not isinstance(self.raw, dict):
            raise InputError(f"{path}: not the JSON object of `vibrheo fit --json`")
        if self.raw.get("format") == "vibrheo-law":
            note(f"{path} is a law file, not `vibrheo fit --json` output: using it as --law (no sigmoids, no mu(I) fits)")
            self.law = law_or_none(vibrheo, path)
            self.raw = {}
            return
        if "mu_s0" not in self.raw:
            raise InputError(f"{path}: no mu_s0: not the output of `vibrheo fit --json`")
        missing = [k for k in ("runs", "minima", "stage_b") if not isinstance(self.raw.get(k), (list, dict))]
        if missing:
            raise InputError(f"{path}: no {', '.join(missing)}: written by an older `vibrheo fit --json` "
                             "(the figures need what it writes now): fit again")
        n_runs = self.raw.get("n_runs")
        if isinstance(n_runs, int) and n_runs != data.n:
            note(f"warning: {path} was fitted to {n_runs} runs, {data.path} has {data.n}: another dataset?")
        # The fitted law: the law file the fit wrote (`law_file`, beside the fit's output).
        law_file = self.raw.get("law_file")
        if isinstance(law_file, str) and law_file:
            if not os.path.isabs(law_file):
                law_file = os.path.join(os.path.dirname(os.path.abspath(path)), law_file)
            if os.path.exists(law_file):
                self.law = law_or_none(vibrheo, law_file)
            else:
                note(f"{path}: its law file {law_file} is not there: no law curves from the fit")

    def __bool__(self):
        return bool(self.raw)

    def mu_of_I(self, form):
        """The fitted parameters {name: value} of 'power' or 'jfp', or None."""
        m = self.raw.get("mu_of_I") or {}
        f = m.get(form)
        if not isinstance(f, dict):
            return None
        pars = {}
        for k, v in (f.get("parameters") or {}).items():
            if isinstance(v, dict) and isinstance(v.get("value"), (int, float)):
                pars[k] = float(v["value"])
            else:
                pars[k] = None
        return pars

    def better(self):
        return (self.raw.get("mu_of_I") or {}).get("better") or ""

    def sigmoids(self):
        out = []
        for s in self.raw.get("sigmoids") or []:
            try:
                p, en = float(s["p_tilde"]), float(s["en"])
            except (KeyError, TypeError, ValueError):
                continue
            ok = bool(s.get("identifiable")) and isinstance(s.get("A_star_squared"), (int, float))
            ci = s.get("A_star_squared_ci")
            out.append({"p": p, "en": en, "n": s.get("n_scans"), "identifiable": ok,
                        "A2": float(s["A_star_squared"]) if ok else None,
                        "ci": (float(ci[0]), float(ci[1])) if ok and isinstance(ci, list) and len(ci) == 2 else None,
                        "mu_s0": s.get("mu_s0"), "curve": curve(s.get("curve"), "A_tilde_squared", "S")})
        return out

    def stage_b(self):
        return self.raw.get("stage_b") or {}

    def mu_of_I_curve(self, form):
        return curve(((self.raw.get("mu_of_I") or {}).get(form) or {}).get("curve"), "I", "mu")

    def staged_by_en(self):
        out = []
        for s in self.raw.get("staged_by_en") or []:
            if not s.get("identifiable") or not isinstance(s.get("beta"), (int, float)) or not isinstance(s.get("C"), (int, float)):
                continue
            out.append({"en": float(s["en"]), "beta": float(s["beta"]), "C": float(s["C"]),
                        "beta_ci": s.get("beta_ci"), "h": s.get("A2_over_p_half"),
                        "curve": curve(s.get("curve"), "p_tilde", "A_star_squared")})
        return out


# ------------------------------------------------------------------------------------------------- the law
DEFAULT_VIBRHEO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "app", "vibrheo")


def usable(vibrheo):
    return bool(vibrheo) and os.access(vibrheo, os.X_OK)


def law_or_none(vibrheo, source):
    """The law at `source`, or None with a note when no vibrheo executable can evaluate it."""
    if not usable(vibrheo):
        note(f"{source}: no vibrheo executable at {vibrheo} to evaluate the law (--vibrheo): no law curves")
        return None
    return Law(vibrheo, source)


class Law:
    """The law as the library evaluates it: `vibrheo law --law SOURCE` for its keys, `vibrheo law --eval` for its
    values (any form; this script holds none of its formulas). SOURCE: a law file or builtin:NAME."""

    def __init__(self, vibrheo, source):
        self.vibrheo, self.source = vibrheo, source
        p = subprocess.run([vibrheo, "law", "--law", source], capture_output=True, text=True)
        if p.returncode != 0:
            raise InputError(f"{source}: not a law vibrheo reads ({p.stderr.strip()})")
        j = json.loads(p.stdout)
        self.label = f"law '{j.get('label', source)}'"
        self.p_ref = float(j["amplitude"]["p_tilde_ref"])
        self.anchors = {float(b["en"]): float(b["beta"]) for b in j["amplitude"]["by_en"]}
        self.weakened_below = float(j.get("weakened_below", 0.5))

    def evaluate(self, **columns):
        """{column: array} of `vibrheo law --eval` at the states given by the named input columns (Gamma, p_tilde,
        e_n, A_tilde or A2_over_p, optionally f_tilde: see `vibrheo law --help`), arrays broadcast to one shape."""
        names = list(columns)
        arrays = np.broadcast_arrays(*[np.asarray(columns[k], dtype=float) for k in names])
        shape = arrays[0].shape
        with tempfile.TemporaryDirectory() as tmp:
            points, values = os.path.join(tmp, "points.csv"), os.path.join(tmp, "values.csv")
            with open(points, "w") as fh:
                fh.write(",".join(names) + "\n")
                for row in zip(*[a.ravel() for a in arrays]):
                    fh.write(",".join(repr(float(v)) for v in row) + "\n")
            r = subprocess.run([self.vibrheo, "law", "--law", self.source, "--eval", points, "--out", values],
                               capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError(f"vibrheo law --eval failed: {r.stderr.strip()}")
            table = np.genfromtxt(values, delimiter=",", names=True)
        return {k: np.atleast_1d(table[k]).reshape(shape) for k in table.dtype.names}

    def A_star_squared(self, p, en):
        return self.evaluate(Gamma=0.0, f_tilde=0.0, A_tilde=0.0, p_tilde=p, e_n=en)["A_star_squared"]

    def A2_over_p_half(self, en):
        """A_tilde^2/p_tilde at the sigmoid's half point, at p_ref."""
        return float(self.A_star_squared(self.p_ref, en).ravel()[0]) / self.p_ref

    def beta(self, en):
        """The anchor's beta at p_ref (None between anchors)."""
        return next((b for e, b in self.anchors.items() if abs(e - en) < 1e-9), None)


# ------------------------------------------------------------------------------------------- the analysis
class Analysis:
    """Per run: mu_s and its normaliser, as the fit's stage (b) gives them (`runs`), and the Gamma scans;
    the scan minima (`minima`). Without a fit: the dataset's mu, no minima."""

    def __init__(self, data, fit, args):
        self.data, self.fit = data, fit
        d = data
        index = {name: i for i, name in enumerate(d.name)}
        self.mu_s = np.array(d.mu, dtype=float)   # without a fit: mu itself (no rate part known)
        self.ref = np.full(d.n, np.nan)
        self.scan = [None] * d.n
        self.mu_s0, self.mu_s0_text, self.rate_text = None, "", "no rate part (no --fit)"
        sb = fit.stage_b() if fit else {}
        self.window = tuple(sb.get("Gamma_window") or ()) or None
        self.f_tilde_max = sb.get("f_tilde_max")
        self.gates = sb.get("gates")
        self.min_open = sb.get("min_readable_opening", 0.0)
        if fit:
            self.mu_s0 = float(sb.get("mu_s0", fit.raw["mu_s0"]))
            better = fit.better()
            self.mu_s0_text = f"mu_s0 = {fmt(self.mu_s0, 4)} (fit" + (f", {better})" if better else ")")
            rp = fit.raw.get("rate_part") or {}
            self.rate_text = (f"rate part {fmt(rp.get('b', 0))} I^{fmt(rp.get('a', 1))}" if rp.get("form") == "power" else
                              f"rate part ({fmt(rp.get('mu_2', 0) - self.mu_s0)}) I/({fmt(rp.get('I_0', 1))} + I)")
            unknown = []
            for r in fit.raw["runs"]:
                i = index.get(r.get("name"))
                if i is None:
                    unknown.append(r.get("name"))
                    continue
                self.mu_s[i], self.ref[i], self.scan[i] = float(r["mu_s"]), float(r["mu_s0"]), r.get("scan")
            if unknown:
                note(f"warning: {fit.path} has {len(unknown)} run(s) not in {d.path} (another dataset?): "
                     + ", ".join(map(str, unknown[:3])))
        if args.mu_s0 is not None:
            self.mu_s0 = args.mu_s0
            self.mu_s0_text = f"mu_s0 = {fmt(self.mu_s0, 4)} (--mu-s0)"
            self.ref = np.full(d.n, args.mu_s0)
        if self.mu_s0 is None:
            note("no --fit and no --mu-s0: the ratios mu/mu_s0 and the scan minima are not drawn")
        self.by_group = bool(fit) and args.mu_s0 is None and bool(sb.get("mu_s0_by_group"))
        self.ratio = self.mu_s / self.ref
        # The Gamma scans: the fit's grouping (without a fit, each vibrated run on its own).
        self.scans = {}
        for i in np.nonzero(d.vibrated)[0]:
            self.scans.setdefault(self.scan[i] if self.scan[i] is not None else d.name[i], []).append(i)
        self.minima = []
        for m in (fit.raw["minima"] if fit else []):
            i = index.get(m.get("run"))
            if i is None:
                continue
            self.minima.append({"i": i, "p": float(m["p_tilde"]), "en": float(m["e_n"]), "A": float(m["A_tilde"]),
                                "X": float(m["A2_over_p"]), "Gamma": float(m["Gamma"]), "f": float(m["f_tilde"]),
                                "mu_min": float(m["mu_min"]), "se": float(m["stderr"]), "ref": float(m["mu_s0"]),
                                "open": float(m["open"]), "S": m.get("S_read"), "S_se": m.get("S_read_stderr"),
                                "ratio": m.get("ratio"), "ratio_se": m.get("ratio_stderr"), "model": m.get("model")})
        with_minimum = {self.scan[m["i"]] for m in self.minima}
        self.skipped = [members[0] for key, members in self.scans.items()
                        if fit and self.scan[members[0]] is not None and key not in with_minimum]
        if self.skipped:
            note(f"{len(self.skipped)} of {len(self.scans)} Gamma scans have no run in the fit's window "
                 f"({self.window_text(plain=True)}): no mu_min")

    def window_text(self, plain=False):
        if not self.window or self.f_tilde_max is None:
            return "the fit's window"
        g, f = (GAM, TF) if not plain else ("Gamma", "f_tilde")
        return f"{g} in [{self.window[0]:g}, {self.window[1]:g}], {f} < {self.f_tilde_max:g}"


# --------------------------------------------------------------------------------------------- helpers
TA, TP, TF, GAM = r"$\tilde{A}$", r"$\tilde{p}$", r"$\tilde{f}$", r"$\Gamma$"
XL = r"$\tilde{A}^2/\tilde{p}$"
MU0, RATIO, EN = r"$\mu_{s,0}$", r"$\mu_s/\mu_{s,0}$", r"$e_n$"
ASTAR2 = r"$(\tilde{A}^*)^2$"


def values(xs, digits=6):
    """The distinct values of xs (rounded to `digits` significant digits), sorted."""
    return sorted({float(f"{x:.{digits}g}") for x in xs})


def same(a, b):
    return abs(a - b) <= 1e-6 * max(abs(a), abs(b), 1e-300)


def lookup(d, x):
    for k, v in d.items():
        if same(k, x):
            return v
    raise KeyError(x)


def log_limits(v, pad=2.0):
    v = np.asarray([x for x in v if x > 0 and np.isfinite(x)])
    if not len(v):
        return None
    return v.min() / pad, v.max() * pad


def new_figure(w, h, nrows=1, ncols=1):
    fig, axes = plt.subplots(nrows, ncols, figsize=(w, h), squeeze=False, constrained_layout=True)
    return fig, axes


def empty_figure(path, written, title, why):
    fig, axes = new_figure(7, 3.5)
    ax = axes[0][0]
    ax.text(0.5, 0.5, why, ha="center", va="center", transform=ax.transAxes, fontsize=10, wrap=True, color="0.3")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=10)
    save(fig, path, written)


def save(fig, path, written):
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    written.append(path)


def p_styles(ps):
    cmap = plt.get_cmap("viridis")
    color = {p: cmap(0.85 * k / max(len(ps) - 1, 1)) for k, p in enumerate(ps)}
    marker = {p: MARKERS[k % len(MARKERS)] for k, p in enumerate(ps)}
    style = {p: LINESTYLES[k % len(LINESTYLES)] for k, p in enumerate(ps)}
    return color, marker, style


def en_styles(ens):
    return ({e: plt.get_cmap("tab10")(k % 10) for k, e in enumerate(ens)},
            {e: MARKERS[k % len(MARKERS)] for k, e in enumerate(ens)})


def sigmoid_for(fit, p, en):
    for s in fit.sigmoids() if fit else []:
        if same(s["p"], p) and same(s["en"], en):
            return s
    return None


# ------------------------------------------------------------------------------------------------ figures
def figure_strain(an, args, path, written):
    """1: F_tau/F_p against strain of representative runs."""
    d = an.data
    title = r"$F_\tau/F_p$ against strain"
    have = [i for i in range(d.n) if d.name[i] in d.series]
    chosen = []  # (index, role)
    if args.runs:
        for name in args.runs:
            if name in d.name and name in d.series:
                chosen.append((d.name.index(name), "--runs"))
            else:
                note(f"figure 1: --runs {name}: " + ("no such run" if name not in d.name else "no series"))
    else:
        # The most weakened by the fit's ratio; without one, by mu itself.
        r = an.ratio if np.isfinite(an.ratio[d.vibrated]).any() else an.mu_s
        vib = [i for i in have if d.vibrated[i] and np.isfinite(r[i])]
        un = [i for i in have if d.unvibrated[i]]
        strong = min(vib, key=lambda i: (r[i], d.name[i])) if vib else None

        def near_strong(i):
            return 0 if strong is not None and same(d.p_tilde[i], d.p_tilde[strong]) and same(d.e_n[i], d.e_n[strong]) else 1

        if un:  # the same (p_tilde, e_n) as the most weakened run first, then the lowest I
            chosen.append((min(un, key=lambda i: (near_strong(i), d.I_target[i], d.name[i])), "unvibrated"))
        if strong is not None:
            rest = [i for i in vib if i != strong]
            if rest:
                target = 0.5 * (1.0 + r[strong])
                mid = min(rest, key=lambda i: (near_strong(i), abs(r[i] - target), d.name[i]))
                chosen.append((mid, "vibrated, intermediate weakening"))
            chosen.append((strong, "vibrated, strongest weakening"))
    if not chosen:
        why = "no series in the dataset (built with --series-points 0?)" if not d.series else "no run with a series"
        note(f"figure 1: {why}")
        empty_figure(path, written, title, why)
        return
    fig, axes = new_figure(8.5, 4.5)
    ax = axes[0][0]
    for i, role in chosen:
        s, m = d.series[d.name[i]]
        groups = f"{TP} {fmt(d.p_tilde[i])}, {EN} {fmt(d.e_n[i])}, $I$ {fmt(d.I_target[i])}"
        if not d.unvibrated[i]:
            groups += f", {TA} {fmt(d.A_tilde[i])}, {GAM} {fmt(d.Gamma[i])}, {TF} {fmt(d.f_tilde[i])}"
        extra = ""
        if not d.unvibrated[i] and np.isfinite(an.ratio[i]):
            extra = f", {RATIO} = {an.ratio[i]:.2f}"
        line, = ax.plot(s, m, lw=0.8, label=f"{role}: {groups}\n    $\\mu$ = {d.mu[i]:.4f} $\\pm$ {d.mu_stderr[i]:.4f}{extra}")
        start = d.steady_start[i] if np.isfinite(d.steady_start[i]) else s[0]
        ax.hlines(d.mu[i], start, s[-1], colors=line.get_color(), linestyles="--", lw=1.2)
    ax.set_xlabel(r"shear strain $\gamma$")
    ax.set_ylabel(r"$F_\tau/F_p$")
    ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    ax.set_title(title + " (block means of the samples; dashed: the steady-state mean $\\mu$ from the MSER cut)",
                 fontsize=9)
    save(fig, path, written)


def figure_mu_of_I(an, fit, path, written):
    """2: mu(I) of the unvibrated runs with the fitted forms."""
    d = an.data
    title = r"$\mu(I)$ without vibration"
    un = np.nonzero(d.unvibrated & (d.I > 0))[0]
    if not len(un):
        note("figure 2: no unvibrated run with I > 0")
        empty_figure(path, written, title, "no unvibrated run in the dataset")
        return
    fig, axes = new_figure(7.5, 4.8)
    ax = axes[0][0]
    ps = values(d.p_tilde[un])
    ens = values(d.e_n[un])
    p_color, _, _ = p_styles(ps)
    _, en_marker = en_styles(ens)
    for p in ps:
        for e in ens:
            sel = [i for i in un if same(d.p_tilde[i], p) and same(d.e_n[i], e)]
            if sel:
                ax.errorbar(d.I[sel], d.mu[sel], yerr=d.mu_stderr[sel], fmt=en_marker[e], ms=5, capsize=2,
                            color=p_color[p], ls="none", label=f"{TP} {fmt(p)}, {EN} {fmt(e)} ({len(sel)} run{'s' if len(sel) > 1 else ''})")
    better = fit.better() if fit else ""
    drawn = False
    for form, color in (("power", "k"), ("jfp", "tab:red")):
        pars = fit.mu_of_I(form) if fit else None
        c = fit.mu_of_I_curve(form) if fit else None
        if not pars:
            continue
        if c is None:
            note(f"figure 2: the {form} fit has a parameter that is not identifiable (no curve): not drawn")
            continue
        grid, y = c
        if form == "power":
            lab = f"power law: $\\mu$ = {fmt(pars['mu_s'], 4)} + {fmt(pars['b'])} $I^{{{fmt(pars['a'])}}}$"
        else:
            lab = (f"JFP: $\\mu_s$ = {fmt(pars['mu_s'], 4)}, $\\mu_2$ = {fmt(pars['mu_2'])}, "
                   f"$I_0$ = {fmt(10 ** pars['log10_I_0'])}")
        aic = ((fit.raw.get("mu_of_I") or {}).get(form) or {}).get("aic")
        if isinstance(aic, (int, float)):
            lab += f" (AIC {aic:.1f})"
        if form == better:
            lab += ": the better fit"
        ax.plot(grid, y, color=color, lw=1.4 if form == better else 0.9, ls="-" if form == better else "--", label=lab)
        drawn = True
    if not drawn:
        why = "no --fit" if not fit else "the fit has no mu(I) fit (fewer than 4 unvibrated runs?)"
        note(f"figure 2: {why}: no mu(I) curve")
        if an.mu_s0:
            ax.axhline(an.mu_s0, color="0.5", ls=":", lw=1, label=an.mu_s0_text.replace("mu_s0", MU0))
    ax.set_xscale("log")
    ax.set_xlabel(r"$I$ (measured, $v/\langle H\rangle$)")
    ax.set_ylabel(r"$\mu = \langle F_\tau\rangle/F_p$")
    ax.legend(fontsize=7)
    ax.set_title(title + " (error bars: moving-block bootstrap standard errors)", fontsize=9)
    save(fig, path, written)


def figure_mu_vs_Gamma(an, path, written):
    """3: mu_s/mu_s0 against Gamma and against f_tilde, one line per scan."""
    d = an.data
    vib = d.vibrated
    title = f"{RATIO} against {GAM} and {TF} at fixed {TA}"
    ens = values(d.e_n[vib])
    if not ens or an.mu_s0 is None:
        why = "no vibrated run in the dataset" if not ens else "mu_s0 unknown (no --fit; give --fit or --mu-s0)"
        note(f"figure 3: {why}")
        empty_figure(path, written, title, why)
        return
    ps = values(d.p_tilde[vib])
    _, p_marker, p_style = p_styles(ps)
    X = d.A2_over_p[vib]
    norm = LogNorm(vmin=X.min(), vmax=X.max()) if X.max() > X.min() else LogNorm(vmin=X.min() / 10, vmax=X.max() * 10)
    cmap = ListedColormap(plt.get_cmap("viridis")(np.linspace(0.0, 0.9, 256)))
    fig, axes = new_figure(11, 3.3 * len(ens) + 0.8, len(ens), 2)
    singles = 0
    for r, e in enumerate(ens):
        axG, axf = axes[r]
        scans = sorted((m for m in an.scans.values() if same(d.e_n[m[0]], e)),
                       key=lambda m: (d.p_tilde[m[0]], d.A_tilde[m[0]]))
        for members in scans:
            i0 = members[0]
            c = cmap(norm(d.A2_over_p[i0]))
            mk, ls = lookup(p_marker, d.p_tilde[i0]), lookup(p_style, d.p_tilde[i0])
            by_I = {}  # one line per (A_tilde, I); seeds are points of the same line
            for i in members:
                by_I.setdefault(float(f"{d.I_target[i]:.6g}"), []).append(i)
            for pts in by_I.values():
                singles += len(pts) == 1
                for ax, x in ((axG, d.Gamma), (axf, d.f_tilde)):
                    order = sorted(pts, key=lambda i: x[i])
                    ax.plot(x[order], an.ratio[order], color=c, ls=ls, lw=1, marker=mk, ms=4, mfc=c, mec=c)
                    high = [i for i in order if d.f_tilde[i] >= 1.0]
                    if high:
                        ax.plot(x[high], an.ratio[high], ls="none", marker=mk, ms=4, mfc="white", mec=c)
        for ax, lab in ((axG, GAM), (axf, TF)):
            ax.set_xscale("log")
            ax.axhline(1.0, color="0.6", lw=0.6)
            ax.axhline(0.5, color="0.6", lw=0.6, ls=":")
            ax.set_ylabel(f"{RATIO}   ({EN} = {fmt(e)})")
            ax.set_xlabel(lab)
        for g in an.window or ():
            axG.axvline(g, color="k", ls="--", lw=0.7)
        axf.axvline(1.0, color="k", ls="--", lw=0.7)
    handles = [Line2D([], [], color="0.3", ls=p_style[p], marker=p_marker[p], label=f"{TP} {fmt(p)}") for p in ps]
    handles.append(Line2D([], [], color="0.3", ls="none", marker="o", mfc="white", label=f"{TF} $\\geq$ 1"))
    axes[0][0].legend(handles=handles, fontsize=7, loc="lower left")
    axes[0][0].set_title(f"against {GAM} (dashed: the window of $\\mu_{{min}}$)", fontsize=9)
    axes[0][1].set_title(f"against {TF} (dashed: {TF} = 1)", fontsize=9)
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=min(0.9, 0.35 + 0.2 * len(ens)),
                 aspect=30, label=f"{XL} of the scan")
    ref = (f"{MU0}: the fit's unvibrated $\\mu_s$ of each ({TP}, {EN}, $I$) (mu_s0_by_group)" if an.by_group
           else an.mu_s0_text.replace("mu_s0", MU0))
    fig.suptitle(f"{title}: one line per Gamma scan, $\\mu_s$ = $\\mu$ - rate part; {ref}", fontsize=10)
    if singles:
        note(f"figure 3: {singles} scan(s) with one point (drawn as a point)")
    save(fig, path, written)


def figure_mu_min(an, fit, path, written):
    """4: mu_min against A_tilde^2 per (p_tilde, e_n), with the sigmoids."""
    d = an.data
    title = f"$\\mu_{{min}}$ against {TA}$^2$"
    ens = values(m["en"] for m in an.minima)
    if not ens:
        why = ("no vibrated run" if not d.vibrated.any() else "no --fit (the scan minima are the fit's)" if not fit
               else f"no Gamma scan has a run with {an.window_text(plain=True)}")
        note(f"figure 4: {why}")
        empty_figure(path, written, title, why)
        return
    ps = values(m["p"] for m in an.minima)
    p_color, p_marker, _ = p_styles(ps)
    fig, axes = new_figure(5.0 * len(ens), 4.6, 1, len(ens))
    for ax, e in zip(axes[0], ens):
        for p in ps:
            ms = sorted([m for m in an.minima if same(m["en"], e) and same(m["p"], p)], key=lambda m: m["A"])
            if not ms:
                continue
            A2 = np.array([m["A"] ** 2 for m in ms])
            c = p_color[p]
            ax.errorbar(A2, [m["mu_min"] for m in ms], yerr=[m["se"] for m in ms], fmt=p_marker[p], ms=5, capsize=2,
                        color=c, ls="none", label=f"{TP} {fmt(p)} ({len(ms)} scan{'s' if len(ms) > 1 else ''})")
            s = sigmoid_for(fit, p, e)
            if s and s["identifiable"] and s["curve"] is not None:
                g, S = s["curve"]
                ci = f" [{fmt(s['ci'][0], 2)}, {fmt(s['ci'][1], 2)}]" if s["ci"] else ""
                mu0 = s["mu_s0"] if s["mu_s0"] is not None else an.mu_s0  # the fit's normaliser of these scans
                ax.plot(g, mu0 * S, color=c, lw=1,
                        label=f"    {ASTAR2} = {fmt(s['A2'])}{ci}" + (", gates open" if an.gates else ""))
                # Stage (b)'s model of each minimum, mu_s0 {1 - G F [1 - S]} at the scan's Gamma, f_tilde (the
                # fit's), where it differs from the line: gates not fully open, or another normaliser.
                shown = [(a2, m["model"]) for a2, m in zip(A2, ms) if m["model"] is not None
                         and (m["open"] < 1.0 - 1e-9 or abs(m["ref"] - mu0) > 1e-9 * mu0)]
                if shown:
                    ax.plot([x for x, _ in shown], [y for _, y in shown], ls="none", marker=p_marker[p], ms=9,
                            mfc="none", mec=c, mew=0.9, label=f"    the fit's model at each scan's {GAM}, {TF}")
                if s["ci"]:
                    ax.axvspan(s["ci"][0], s["ci"][1], color=c, alpha=0.12, lw=0)
            elif s:
                ax.plot([], [], " ", label=f"    {ASTAR2} not identifiable")
            elif len(ms) < 2:
                ax.plot([], [], " ", label="    one scan: no sigmoid fit")
        if an.mu_s0:
            ax.axhline(an.mu_s0, color="0.5", lw=0.7)
            ax.axhline(0.5 * an.mu_s0, color="0.5", lw=0.7, ls=":")
        n_skip = sum(1 for i in an.skipped if same(d.e_n[i], e))
        ax.set_xscale("log")
        # At least two decades of A~^2 and the whole range from 0, also for a panel of one or two scans.
        panel = [m["A"] ** 2 for m in an.minima if same(m["en"], e)]
        if max(panel) / min(panel) < 10:
            mid = math.sqrt(max(panel) * min(panel))
            ax.set_xlim(mid / 30, mid * 30)
        ax.set_ylim(bottom=min(ax.get_ylim()[0], -0.05 * (an.mu_s0 or 0.1)))
        ax.set_xlabel(f"{TA}$^2$")
        ax.set_ylabel(r"$\mu_{min}$")
        ax.set_title(f"{EN} = {fmt(e)}" + (f" ({n_skip} scans have no point in the window)" if n_skip else ""),
                     fontsize=9)
        ax.legend(fontsize=7)
    if an.gates:
        g = an.gates
        sig = (f"lines: the fitted sigmoid {MU0} S, S = {{1 - tanh[log$_{{10}}$({TA}$^2$/{ASTAR2})]}}/2 (gates open), "
               f"{MU0} " + ("the group's unvibrated $\\mu_s$ (mu_s0_by_group)" if an.by_group
                            else an.mu_s0_text.replace("mu_s0", "").strip()) +
               f";\nhollow: the model fitted, {MU0} {{1 - G({GAM}) F({TF}) [1 - S]}} at each scan's {GAM}, {TF}, "
               f"gates held at {GAM}$_{{on}}$ {fmt(g['Gamma_on'])}, {GAM}$_{{full}}$ {fmt(g['Gamma_full'])}, "
               f"{TF}$_{{full}}$ {fmt(g['f_tilde_full'])}, {TF}$_{{off}}$ {fmt(g['f_tilde_off'])} "
               "(drawn where it differs from the line)")
    else:
        sig = (f"sigmoid {MU0}/2 {{1 - tanh[log$_{{10}}$({TA}$^2$/{ASTAR2})]}} of the fit, "
               + an.mu_s0_text.replace("mu_s0", MU0))
    fig.suptitle(f"{title}: the lowest $\\mu$ - rate part of each Gamma scan with {an.window_text()}; {sig}", fontsize=9)
    save(fig, path, written)


def figure_A_star(an, fit, law, path, written):
    """5: (A_tilde*)^2 against p_tilde per e_n."""
    title = f"{ASTAR2} against {TP}"
    sig = fit.sigmoids() if fit else []
    ok = [s for s in sig if s["identifiable"]]
    if not ok:
        why = ("no --fit (the A*^2 are the fit's sigmoids)" if not fit else
               "the fit has no identifiable A*^2" if sig else "the fit has no sigmoid fit")
        note(f"figure 5: {why}")
        empty_figure(path, written, title, why)
        return
    fig, axes = new_figure(7.5, 5)
    ax = axes[0][0]
    ens = values(s["en"] for s in sig)
    colors, markers = en_styles(ens)
    staged = fit.staged_by_en()
    allp = [s["p"] for s in sig]
    grid = np.logspace(math.log10(min(allp)) - 0.5, math.log10(max(allp)) + 0.5, 50)
    joint = law is not None and fit.raw.get("values_from") == "joint" and law is fit.law
    for e in ens:
        pts = sorted([s for s in ok if same(s["en"], e)], key=lambda s: s["p"])
        c = colors[e]
        if pts:
            y = np.array([s["A2"] for s in pts])
            lo = np.array([s["A2"] - s["ci"][0] if s["ci"] else 0 for s in pts])
            hi = np.array([s["ci"][1] - s["A2"] if s["ci"] else 0 for s in pts])
            ax.errorbar([s["p"] for s in pts], y, yerr=[lo, hi], fmt=markers[e], color=c, ms=6, capsize=3, ls="none",
                        label=f"{EN} {fmt(e)}: sigmoid fits")
        n_bad = sum(1 for s in sig if same(s["en"], e) and not s["identifiable"])
        if n_bad:
            ax.plot([], [], " ", label=f"    {n_bad} pressure(s) with {ASTAR2} not identifiable")
        st = [s for s in staged if same(s["en"], e)]
        if st and st[0]["curve"] is not None:
            s = st[0]
            ci = s["beta_ci"]
            ci = f" [{fmt(ci[0], 2)}, {fmt(ci[1], 2)}]" if isinstance(ci, list) and len(ci) == 2 else ""
            ax.plot(*s["curve"], color=c, lw=1,
                    label=f"    $C\\,\\tilde{{p}}^\\beta$: $C$ = {fmt(s['C'])}, $\\beta$ = {fmt(s['beta'])}{ci}")
        elif pts:
            ax.plot([], [], " ", label=r"    $C$, $\beta$ not identifiable (fewer than 2 pressures)")
        if law is not None and (joint or law is not fit.law):
            b = law.beta(e)
            ax.plot(grid, law.A_star_squared(grid, e), color=c, lw=1, ls="--",
                    label=f"    {'the joint fit' if joint else law.label}" + (f": $\\beta$ = {fmt(b)}" if b is not None else ""))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(TP)
    ax.set_ylabel(ASTAR2)
    ax.legend(fontsize=7)
    ax.set_title(f"{title}: the sigmoid fits (95 % intervals) and {ASTAR2} = $C\\,\\tilde{{p}}^\\beta$ per {EN}",
                 fontsize=9)
    save(fig, path, written)


def figure_collapse(an, fit, law, path, written):
    """6: mu_min/mu_s0 against A_tilde^2/p_tilde, one panel per e_n (the paper's Fig. 3c-e)."""
    title = f"$\\mu_{{min}}/\\mu_{{s,0}}$ against {XL}"
    ms = an.minima
    if not ms:
        why = "no scan minimum (see figure 4)"
        note(f"figure 6: {why}")
        empty_figure(path, written, title, why)
        return
    ens = values(m["en"] for m in ms)
    ps = values(m["p"] for m in ms)
    p_color, p_marker, p_style = p_styles(ps)
    span = [m["X"] for m in ms] + ([law.A2_over_p_half(e) for e in ens] if law is not None else [])
    lo, hi = log_limits(span, 30.0)
    grid = np.logspace(math.log10(lo), math.log10(hi), 300)
    fig, axes = new_figure(4.8 * len(ens), 4.6, 1, len(ens))
    for ax, e in zip(axes[0], ens):
        if law is not None:
            h = law.A2_over_p_half(e)
            S = law.evaluate(Gamma=0.0, f_tilde=0.0, A2_over_p=grid, p_tilde=law.p_ref, e_n=e)["S"]
            ax.plot(grid, S, color="0.2", lw=5, alpha=0.2,
                    label=f"law at {TP} = {fmt(law.p_ref)}: half at {fmt(h)}")
        for p in ps:
            sel = sorted([m for m in ms if same(m["en"], e) and same(m["p"], p)], key=lambda m: m["X"])
            if not sel:
                continue
            c = p_color[p]
            # The sigmoid the fit reads from each point through its gates, S = 1 - (1 - mu_min/mu_s0)/(G F), where
            # they are open enough to read it; the others hollow, mu_min/mu_s0 uncorrected.
            ok = [m for m in sel if m["S"] is not None]
            shut = [m for m in sel if m["S"] is None]
            if ok:
                ax.errorbar([m["X"] for m in ok], [m["S"] for m in ok], yerr=[m["S_se"] for m in ok], fmt=p_marker[p],
                            color=c, ms=5, capsize=2, ls="none", label=f"{TP} {fmt(p)}")
            if shut:
                ax.plot([m["X"] for m in shut], [m["ratio"] for m in shut], ls="none",
                        marker=p_marker[p], ms=5, mfc="none", mec=c,
                        label=f"{TP} {fmt(p)}: gates shut (G F $\\leq$ {fmt(an.min_open)}), uncorrected")
            s = sigmoid_for(fit, p, e)
            if s and s["identifiable"] and s["curve"] is not None:
                ax.plot(s["curve"][0] / p, s["curve"][1], color=c, ls=p_style[p], lw=1,
                        label=f"    sigmoid: half at {fmt(s['A2'] / p)}")
        ax.axhline(1.0, color="0.6", lw=0.6)
        ax.axhline(0.5, color="0.6", lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.set_xlim(lo, hi)
        ax.set_xlabel(XL)
        ax.set_ylabel((r"$1 - (1 - \mu_{min}/\mu_{s,0})/(G F)$" if an.gates else r"$\mu_{min}/\mu_{s,0}$")
                      + (f" ({MU0} per {TP}, {EN})" if an.by_group else ""))
        ax.set_title(f"{EN} = {fmt(e)}", fontsize=9)
        ax.legend(fontsize=7, loc="lower left")
    thick = f"; thick grey: {law.label}" if law is not None else "; no law given"
    gated = ""
    if an.gates:
        gated = (f"\npoints: the gate-corrected ratio 1 - (1 - $\\mu_{{min}}/\\mu_{{s,0}}$)/(G({GAM}) F({TF})) at "
                 f"each scan's {GAM}, {TF} (stage (b)'s gates), i.e. the sigmoid S the fit reads from it"
                 + (f", {MU0} of the scan's ({TP}, {EN}, $I$)" if an.by_group else ""))
    fig.suptitle(f"The collapse: {title} (lines: the sigmoid of each ({TP}, {EN}){thick}){gated}", fontsize=9)
    save(fig, path, written)


def figure_phase(an, law, path, written):
    """7: the phase diagram in (Gamma, A_tilde^2/p_tilde)."""
    d = an.data
    title = f"Phase diagram in ({GAM}, {XL})"
    vib = np.nonzero(d.vibrated & (d.Gamma > 0) & np.isfinite(an.ratio))[0]
    if not len(vib):
        why = "no vibrated run in the dataset" if not d.vibrated.any() else "mu_s0 unknown (no --fit; give --fit or --mu-s0)"
        note(f"figure 7: {why}")
        empty_figure(path, written, title, why)
        return
    ens = values(d.e_n[vib])
    ps = values(d.p_tilde[vib])
    fig, axes = new_figure(4.6 * len(ens) + 1.4, 5.0, 1, len(ens))
    norm = Normalize(vmin=0.0, vmax=1.2)
    cmap = plt.get_cmap("RdYlBu")
    g_lo, g_hi = log_limits(d.Gamma[vib], 3.0)
    x_lo, x_hi = log_limits(d.A2_over_p[vib], 3.0)
    xlim = (min(g_lo, 0.1), max(g_hi, 1e3))
    ylim = (min(x_lo, 1e-3), max(x_hi, 1e4))
    # Points of different p~ at the same (Gamma, A~^2/p~) are drawn shifted by a factor in A~^2/p~.
    shift = {p: 10 ** (0.1 * (k - (len(ps) - 1) / 2)) for k, p in enumerate(ps)}
    style = {p: LINESTYLES[k % len(LINESTYLES)] for k, p in enumerate(ps)}
    green = {p: plt.get_cmap("Greens")(0.5 + 0.45 * k / max(len(ps) - 1, 1)) for k, p in enumerate(ps)}
    gx = np.logspace(math.log10(xlim[0]), math.log10(xlim[1]), 300)
    gy = np.logspace(math.log10(ylim[0]), math.log10(ylim[1]), 300)
    GG, XX = np.meshgrid(gx, gy)
    no_threshold = set()
    for ax, e in zip(axes[0], ens):
        for p in ps:
            sel = [i for i in vib if same(d.e_n[i], e) and same(d.p_tilde[i], p)]
            for low_f, mk in ((True, "o"), (False, "^")):
                s2 = [i for i in sel if (d.f_tilde[i] < 1.0) == low_f]
                if s2:
                    ax.scatter(d.Gamma[s2], d.A2_over_p[s2] * shift[p], c=an.ratio[s2], cmap=cmap, norm=norm,
                               marker=mk, s=34, edgecolors="k", linewidths=0.4, zorder=3)
            if law is not None:
                # The law and Melosh's ratio (A~ Gamma/p~)^(1/2) as the library evaluates them on the grid.
                v = law.evaluate(Gamma=GG, A2_over_p=XX, p_tilde=p, e_n=e)
                W, M = v["w"], v["melosh_ratio"]
                if M.min() < 1.0 < M.max():
                    ax.contour(GG, XX, M, levels=[1.0], colors=["0.3"], linewidths=0.8, linestyles=[style[p]])
                if W.min() < law.weakened_below < W.max():
                    ax.contour(GG, XX, W, levels=[law.weakened_below], colors=[green[p]], linewidths=1.8,
                               linestyles=[style[p]])
                else:
                    no_threshold.add((p, e))
        ax.axvline(1.0, color="k", ls="--", lw=0.9)
        ax.axhline(1.0, color="0.5", ls="-.", lw=0.6)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_xlabel(GAM)
        ax.set_ylabel(XL)
        ax.set_title(f"{EN} = {fmt(e)} ({sum(1 for i in vib if same(d.e_n[i], e))} runs)", fontsize=9)
    handles = [Line2D([], [], ls="none", marker="o", mfc="0.8", mec="k", label=f"{TF} < 1"),
               Line2D([], [], ls="none", marker="^", mfc="0.8", mec="k", label=f"{TF} $\\geq$ 1"),
               Line2D([], [], color="k", ls="--", label=f"{GAM} = 1 (Dijksman)"),
               Line2D([], [], color="0.5", ls="-.", lw=0.6, label=f"{XL} = 1")]
    if law is not None:
        for p in ps:
            handles.append(Line2D([], [], color="0.3", ls=style[p], lw=0.8,
                                  label=f"Melosh $(\\tilde{{A}}\\Gamma/\\tilde{{p}})^{{1/2}}$ = 1 at {TP} {fmt(p)}"))
        for p in ps:
            handles.append(Line2D([], [], color=green[p], ls=style[p], lw=1.8,
                                  label=f"law: {RATIO} = {fmt(law.weakened_below)} at {TP} {fmt(p)}"))
    fig.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=3, frameon=False)
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.9, aspect=30,
                 label=RATIO + (f" (per {TP}, {EN})" if an.by_group else ""))
    shifts = ", ".join(f"x{shift[p]:.2f} at {TP} {fmt(p)}" for p in ps) if len(ps) > 1 else ""
    fig.suptitle(title + (f", {law.label}" if law is not None else " (no law given: no threshold)")
                 + (f"\npoints shifted in {XL} for visibility: {shifts}" if shifts else ""), fontsize=9)
    if law is None:
        note("figure 7: no --fit or --law: the law's threshold and Melosh's line are not drawn")
    elif no_threshold:
        note("figure 7: the law does not cross mu_s/mu_s0 = 0.5 inside the frame at " +
             ", ".join(f"(p_tilde {fmt(p)}, e_n {fmt(e)})" for p, e in sorted(no_threshold)))
    save(fig, path, written)


# ---------------------------------------------------------------------------------------------------- main
def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset", help="dataset file (HDF5) written by `vibrheo dataset build`")
    parser.add_argument("--fit", help="output of `vibrheo fit DATASET --out law.json --json`")
    parser.add_argument("--law", help="a law file or builtin:NAME (the law drawn in figures 5 - 7); default: the fit's")
    parser.add_argument("--vibrheo", default=os.environ.get("VIBRHEO", DEFAULT_VIBRHEO),
                        help="the vibrheo executable that evaluates the law (`vibrheo law --eval`); default: $VIBRHEO, "
                             "else build/app/vibrheo of this repository")
    parser.add_argument("--out-dir", default="docs/figures", help="folder of the PNGs (created if missing)")
    parser.add_argument("--prefix", default="calibration-", help="start of the PNGs' names")
    parser.add_argument("--runs", nargs="+", metavar="NAME", help="figure 1: these runs instead of the automatic choice")
    parser.add_argument("--mu-s0", type=float,
                        help="normalise the runs' mu_s (figures 3, 7) by this instead of the fit's stage-(b) normalisers "
                             "(mu itself without --fit); the scan minima (figures 4, 6) stay the fit's")
    args = parser.parse_args()
    try:
        data = Dataset(args.dataset)
        fit = Fit(args.fit, data, args.vibrheo)
        law = fit.law
        if args.law:
            law = Law(args.vibrheo, args.law) if usable(args.vibrheo) else None
            if law is None:
                note(f"--law {args.law}: no vibrheo executable at {args.vibrheo} to evaluate it (--vibrheo): no law curves")
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    try:
        os.makedirs(args.out_dir, exist_ok=True)
    except OSError as e:
        print(f"error: {args.out_dir}: cannot create it ({e.strerror})", file=sys.stderr)
        return 2
    an = Analysis(data, fit, args)
    note(f"{args.dataset}: {data.n} runs ({int(data.unvibrated.sum())} unvibrated, {len(an.scans)} Gamma scans, "
         f"{len(an.minima)} with a mu_min, {len(data.series)} series); {an.mu_s0_text or 'mu_s0 unknown'}; "
         f"{an.rate_text}")
    figures = [
        ("1-strain", lambda p, w: figure_strain(an, args, p, w)),
        ("2-mu-of-I", lambda p, w: figure_mu_of_I(an, fit, p, w)),
        ("3-mu-vs-Gamma", lambda p, w: figure_mu_vs_Gamma(an, p, w)),
        ("4-mu-min", lambda p, w: figure_mu_min(an, fit, p, w)),
        ("5-A-star", lambda p, w: figure_A_star(an, fit, law, p, w)),
        ("6-collapse", lambda p, w: figure_collapse(an, fit, law, p, w)),
        ("7-phase-diagram", lambda p, w: figure_phase(an, law, p, w)),
    ]
    written, failed = [], []
    for stem, draw in figures:
        try:
            draw(os.path.join(args.out_dir, f"{args.prefix}{stem}.png"), written)
        except Exception:  # a bug, not missing data: say so and draw the others
            failed.append(stem)
            print(f"error: figure {stem} failed:\n{traceback.format_exc()}", file=sys.stderr)
            plt.close("all")
    for p in written:
        print(p)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
