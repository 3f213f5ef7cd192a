#!/usr/bin/python3
"""The calibrated law against the paper's numbers, as a Markdown table (for docs/calibration.md).

    scripts/compare_with_paper.py FIT.json [--dataset DATASET.h5] [--law LAW.json --against-law OTHER.json]
                                  [--out TABLE.md]

FIT.json is the output of `vibrheo fit ... --json`. The paper's values (Clark et al., "Frictional weakening of
vibrated granular flows", the text around its Fig. 3):
  - mu_s0 ~ 0.12 for frictionless spheres (Sec. "Simulations", Fig. 1c);
  - beta = 0.76 +- 0.09, 0.92 +- 0.13, 0.90 +- 0.02 for e_n = 0.2, 0.5, 0.8 (the p_tilde = 1e-2 point left out
    for e_n = 0.2);
  - the collapse: mu_min/mu_s0 falls to ~0 near A_tilde^2/p_tilde = 1e2, 1e1, 1e0 for e_n = 0.2, 0.5, 0.8.
The fit's A2_over_p_half is where its sigmoid gives mu_min = mu_s0/2 (at p_tilde = p_tilde_ref), its
A2_over_p_tenth where it reaches 0.1 (x_half 10^atanh(0.8) = 12.5 x_half), the column compared with the paper's
"falls to ~0"; every number is the fit's (`vibrheo fit --json`), none is computed here. With --dataset, the unvibrated mu per p_tilde is listed too (the cell-size and
pressure shifts of mu_s0). With --law and --against-law (two law files, e.g. the calibrated default and
`vibrheo law --law builtin:paper-figures`), a second table sets their parameters side by side. Only the standard
library is needed (h5py for --dataset).
"""
import argparse
import json
import math
import os
import sys

from law_form_name import changed_choices

PAPER_BETA = {0.2: (0.76, 0.09), 0.5: (0.92, 0.13), 0.8: (0.90, 0.02)}
PAPER_COLLAPSE = {0.2: 1e2, 0.5: 1e1, 0.8: 1e0}
PAPER_MU_S0 = 0.12


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "not identifiable"
    return f"{x:.{digits}g}"


def fmt_ci(ci, digits=3):
    if not ci or ci[0] is None or ci[1] is None:
        return ""
    return f" [{ci[0]:.{digits}g}, {ci[1]:.{digits}g}]"


def nearest_paper(en, table):
    key = min(table, key=lambda k: abs(k - en))
    return table[key] if abs(key - en) < 1e-6 else None


def unvibrated_rows(path):
    try:
        import h5py  # only for --dataset
    except ImportError:
        sys.exit(f"error: --dataset needs h5py ({sys.executable} lacks it: use /usr/bin/python3 with python3-h5py)")
    with h5py.File(path, "r") as f:
        t = f["table"]
        A = t["A_tilde"][:]
        rows = {}
        for i in range(len(A)):
            if A[i] != 0.0:
                continue
            key = (float(t["p_tilde"][i]), float(t["e_n"][i]), float(t["I_target"][i]))
            rows[key] = (float(t["mu"][i]), float(t["mu_stderr"][i]))
    return rows


def cost_line(path):
    """What the dataset's runs cost, summed from their records' wall times and particle-steps."""
    import h5py  # only for --dataset (unvibrated_rows has checked it)
    with h5py.File(path, "r") as f:
        t = f["table"]
        shear = float(sum(t["wall_s"][:]))
        prep = float(sum(t["preparation_wall_s"][:]))
        steps = float(sum(t["particle_steps"][:]))
        n = len(t["wall_s"])
    return (f"The dataset's {n} runs cost {(shear + prep) / 3600:.1f} core-hours ({shear / 3600:.1f} of shear, "
            f"{prep / 3600:.1f} of preparation: their records' wall times) and {steps:.3g} particle-steps.\n")


def local_beta_rows(fit):
    """beta between each two adjacent pressures with identifiable sigmoids, per e_n, as the fit computed it
    (`local_betas`: the slope of log10 A*^2 against log10 p_tilde, with its 95 % interval). The law's beta is one
    power law over every pressure; these show whether A*^2 follows one."""
    rows = []
    for b in fit.get("local_betas") or []:
        en = b["e_n"]
        paper = nearest_paper(en, PAPER_BETA)
        paper_text = f"{paper[0]:.2f} +- {paper[1]:.2f} (one power law)" if paper else "-"
        rows.append(f"| beta between p_tilde = {b['p_tilde_lo']:g} and {b['p_tilde_hi']:g} (the two sigmoids' A*^2) | "
                    f"{en:g} | {fmt(b['beta'])}{fmt_ci(b['ci95'])} | {paper_text} |")
    return rows


def table(fit, dataset=None):
    out = []
    out.append("| quantity | e_n | this project's DEM (95 %) | paper |")
    out.append("|---|---|---|---|")
    joint_used = fit.get("values_from") == "joint"
    source = "the law's, from the joint fit" if joint_used else "stage a: the law's one mu_s0, from the mu(I) curve"
    out.append(f"| mu_s0 ({source}) | all | {fmt(fit.get('mu_s0'))}{fmt_ci(fit.get('mu_s0_ci'))} | ~{PAPER_MU_S0} |")
    mu_i = fit.get("mu_of_I") or {}
    staged_mu = (((mu_i.get(mu_i.get("better") or "") or {}).get("parameters") or {}).get("mu_s") or {})
    if joint_used and staged_mu.get("value") is not None:
        out.append(f"| mu_s0 (stage a: the static part of the unvibrated mu(I) curve) | all | {fmt(staged_mu['value'])}"
                   f"{fmt_ci(staged_mu.get('ci95'))} | ~{PAPER_MU_S0} |")
    joint_parameters = (fit.get("joint") or {}).get("parameters") or {}
    p_ref = fit.get("p_tilde_ref", 1e-3)
    tenth_over_half = fit.get("sigmoid_tenth_over_half")
    by_en = {round(e["en"], 6): e for e in fit.get("by_en", [])}
    staged = {round(e["en"], 6): e for e in fit.get("staged_by_en", [])}
    ens = sorted(set(by_en) | set(staged) | set(PAPER_BETA))
    # The law's values per e_n (the fit's by_en), else stage (c)'s, else none.
    entry = {en: by_en.get(en) or staged.get(en) for en in ens}
    for en in ens:
        e = entry[en]
        paper = nearest_paper(en, PAPER_BETA)
        paper_text = f"{paper[0]:.2f} +- {paper[1]:.2f}" if paper else "-"
        if e is None:
            out.append(f"| beta | {en:g} | no data | {paper_text} |")
            continue
        law_index = [round(x["en"], 6) for x in fit.get("by_en", [])]
        bound = ""
        if joint_used and en in law_index:
            jb = joint_parameters.get(f"amplitude.by_en[{law_index.index(en)}].beta") or {}
            bound = " (on the fit's bound 0.01)" if jb.get("at_bound") else ""
        out.append(f"| beta | {en:g} | {fmt(e.get('beta'))}{fmt_ci(e.get('beta_ci'))}{bound} | {paper_text} |")
    for en in ens:
        e = entry[en] or {}
        collapse = nearest_paper(en, PAPER_COLLAPSE)
        paper_text = f"{collapse:g} in the paper-figures law (its collapse value read as the half point)" if collapse else "-"
        out.append(f"| A2/p at mu_min = mu_s0/2 (p_tilde = {p_ref:g}) | {en:g} | "
                   f"{fmt(e.get('A2_over_p_half'))}{fmt_ci(e.get('A2_over_p_half_ci'))} | {paper_text} |")
    for en in ens:
        e = entry[en] or {}
        tenth, ci10 = e.get("A2_over_p_tenth"), e.get("A2_over_p_tenth_ci")
        collapse = nearest_paper(en, PAPER_COLLAPSE)
        paper_text = f"~{collapse:g} (mu_min falls to ~0)" if collapse else "-"
        out.append(f"| A2/p at mu_min = 0.1 mu_s0 | {en:g} | {fmt(tenth)}{fmt_ci(ci10)} | {paper_text} |")
    # Stage (b)'s sigmoids, one per (e_n, p_tilde): the half point at each pressure the scans reached, also
    # for an e_n whose beta one pressure cannot give.
    for sg in sorted(fit.get("sigmoids") or [], key=lambda g: (g["en"], g["p_tilde"])):
        en, p = sg["en"], sg["p_tilde"]
        collapse = nearest_paper(en, PAPER_COLLAPSE)
        paper_text = (f"~{collapse / tenth_over_half:.2g} (the paper's collapse ~{collapse:g} over {tenth_over_half:.3g}, at "
                      "every p_tilde for beta = 1)" if collapse and tenth_over_half else "-")
        label = f"A2/p at mu_min = mu_s0/2, the sigmoid at p_tilde = {p:g} ({sg.get('n_scans', '?')} scan minima)"
        if sg.get("identifiable") and sg.get("A_star_squared") is not None:
            ci = sg.get("A_star_squared_ci")
            ci_p = [ci[0] / p, ci[1] / p] if ci and ci[0] is not None and ci[1] is not None else None
            out.append(f"| {label} | {en:g} | {fmt(sg['A_star_squared'] / p)}{fmt_ci(ci_p)} | {paper_text} |")
        else:
            out.append(f"| {label} | {en:g} | not identifiable (the scans do not reach the transition) | {paper_text} |")
    out += local_beta_rows(fit)
    gates = fit.get("gates") or {}
    joint = fit.get("joint") or {}
    not_joint = fit.get("values_from") != "joint"
    held_in_joint = set(joint.get("held") or [])
    # The joint fit's parameter of each gate (its interval is in log10: a gate is fitted as its log10).
    joint_key = {"Gamma_on": "gates.log10_Gamma_on", "V2_on": "gates.log10_V2_on", "f_tilde_off": None}
    for key, paper in (("Gamma_on", "0.1 (no weakening below)"),
                       ("V2_on", "none (the paper's onset is in Gamma alone: 0.1)"),
                       ("f_tilde_off", "1 (no weakening above)"),
                       ("f_tilde_e_n_slope", "none (the paper's cut-off is f_tilde ~ 1 for every e_n)")):
        g = gates.get(key)
        if g is None:
            continue
        value = g.get("value") if isinstance(g, dict) else g
        if not_joint:
            note = " (held at the paper-figures value: the joint fit was not used)"
        elif any(h.startswith("gates.log10_" + key.split("_")[0]) or h == "gates." + key for h in held_in_joint):
            note = " (held at the paper-figures value in the joint fit: the data do not determine it)"
        else:
            note = " (joint fit)"
            jk = joint_key.get(key)
            ci = ((joint.get("parameters") or {}).get(jk) or {}).get("ci95") if jk else None
            if ci and ci[0] is not None and ci[1] is not None:
                note = f" [{fmt(10 ** ci[0])}, {fmt(10 ** ci[1])}] (joint fit)"
        out.append(f"| gate {key} | all | {fmt(value)}{note} | {paper} |")
    if dataset:
        rows = unvibrated_rows(dataset)
        lowest_I = {}
        for (p, en, I) in rows:
            lowest_I[(p, en)] = min(I, lowest_I.get((p, en), I))
        for (p, en), I in sorted(lowest_I.items()):
            mu, se = rows[(p, en, I)]
            out.append(f"| unvibrated mu, p_tilde = {p:g}, I = {I:g} | {en:g} | {mu:.4f} +- {se:.4f} | "
                       f"~{PAPER_MU_S0} (stiff grains, quasi-static) |")
    out.append("")
    out.append(f"Values from the {fit.get('values_from', '?')} fit of {fit.get('n_runs', '?')} runs "
               f"(dataset hash {fit.get('dataset_hash', '?')}).")
    return "\n".join(out) + "\n"


def law_table(law, other, law_name, other_name):
    """Two law files' parameters side by side (Markdown)."""
    undetermined = {u["name"] for u in (law.get("calibration") or {}).get("parameters", []) if not u.get("identifiable")}

    def mark(key, value):
        return f"{fmt(value)} (not determined: kept)" if key in undetermined else fmt(value)

    def rate(l):
        r = l["rate"]
        if r["form"] == "power":
            return f"power: mu_s0 + {r['b']:.3g} I^{r['a']:.3g}"
        return f"JFP: mu_2 = {r['mu_2']:.3g}, I_0 = {r['I_0']:.3g}"

    out = [f"| parameter | {law_name} | {other_name} |", "|---|---|---|"]
    out.append(f"| mu_s0 | {mark('mu_s0', law['mu_s0'])} | {fmt(other['mu_s0'])} |")
    out.append(f"| rate part | {rate(law)} | {rate(other)} |")
    # Each law's gates in its form's keys (onset in Gamma or V2; the frequency gate's e_n slope where it has one).
    keys = list(dict.fromkeys(list(law["gates"]) + list(other["gates"])))
    for g in keys:
        a = mark("gates." + g, law["gates"][g]) if g in law["gates"] else "not in this form"
        b = fmt(other["gates"][g]) if g in other["gates"] else "not in this form"
        out.append(f"| gates.{g} | {a} | {b} |")
    anchors = lambda l: {round(a["en"], 6): a for a in l["amplitude"]["by_en"]}
    la, lo = anchors(law), anchors(other)
    for en in sorted(set(la) | set(lo)):
        for key, label in (("beta", "beta"), ("A2_over_p_half", "A2/p at mu_s0/2 (p_tilde_ref)")):
            idx = list(la).index(en) if en in la else None
            a = mark(f"amplitude.by_en[{idx}].{key}", la[en][key]) if idx is not None else "no anchor (held from the nearest)"
            b = fmt(lo[en][key]) if en in lo else "no anchor"
            out.append(f"| {label}, e_n = {en:g} | {a} | {b} |")
    for key in ("p_tilde", "en", "A2_over_p", "Gamma", "f_tilde"):
        e1, e2 = law["envelope"][key], other["envelope"][key]
        out.append(f"| envelope {key} | [{e1[0]:.3g}, {e1[1]:.3g}] | [{e2[0]:.3g}, {e2[1]:.3g}] |")
    return "\n".join(out) + "\n"


def short_form(name):
    """The choices of a form name that differ from the paper's, or 'paper'."""
    return ", ".join(changed_choices(name)) or "paper"


def group_cell(groups, name):
    g = next((g for g in groups if g.get("group") == name), None)
    return f"{g['rms']:.3f} / {g['max']:.3f}" if g and g.get("n") else "-"


def forms_table(fit):
    """The candidate forms of `vibrheo fit --compare-forms` on the same folds, and the chosen form's error per
    group (the fit's own numbers)."""
    forms = fit.get("forms") or []
    if not forms:
        return ""
    names = sorted({g["group"] for f in forms for g in f.get("cv_by_group", [])})
    def value(n):
        try:
            return float(n.split()[-1])
        except ValueError:
            return math.inf
    en = sorted((n for n in names if n.startswith("e_n")), key=value)
    pt = sorted((n for n in names if n.startswith("p_tilde")), key=value)
    out = ["", "The law forms, cross-validated on the same folds (|d(mu/mu_s0)| of the left-out runs, RMS / max; "
           "`vibrheo fit --compare-forms`):", "",
           "| form | parameters | runs | RMS | max | " + " | ".join(en + pt) + " |",
           "|---|---|---|---|---|" + "---|" * (len(en) + len(pt))]
    for f in forms:
        label = short_form(f["form"]) + (" **(chosen)**" if f.get("chosen") else "") + \
            (" (compared, not a default: `not_a_default` in the fit's output)" if f.get("not_a_default") else "")
        if not f.get("fitted"):
            out.append(f"| {label} | - | - | not fitted: {f.get('why_not', '')} | |" + " |" * (len(en) + len(pt)))
            continue
        cells = [group_cell(f.get("cv_by_group", []), n) for n in en + pt]
        out.append(f"| {label} | {f['n_parameters']} | {f['cv_n']} | {f['cv_rms']:.3f} | {f['cv_max']:.3f} | "
                   + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("fit", help="output of `vibrheo fit ... --json`")
    ap.add_argument("--dataset", help="the dataset, for the unvibrated mu per p_tilde")
    ap.add_argument("--law", help="a law file (the calibrated law) for the side-by-side table")
    ap.add_argument("--against-law", help="the law file to set beside it (the paper-figures law)")
    ap.add_argument("--out", help="write the table here (atomically) instead of stdout")
    a = ap.parse_args()
    if bool(a.law) != bool(a.against_law):
        sys.exit("error: --law and --against-law go together")
    try:
        with open(a.fit) as f:
            fit = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"error: {a.fit}: not a readable fit JSON ({e})")
    if not isinstance(fit, dict) or "by_en" not in fit:
        sys.exit(f"error: {a.fit}: not the output of `vibrheo fit --json` (no by_en)")
    missing = [k for k in ("local_betas", "sigmoid_tenth_over_half") if k not in fit]
    if missing:
        sys.exit(f"error: {a.fit}: no {', '.join(missing)}: written by an older `vibrheo fit --json`; fit again")
    text = table(fit, a.dataset) + forms_table(fit)
    if a.dataset:
        text += "\n" + cost_line(a.dataset)
    if a.law:
        laws = []
        for path in (a.law, a.against_law):
            try:
                with open(path) as f:
                    laws.append(json.load(f))
            except (OSError, json.JSONDecodeError) as e:
                sys.exit(f"error: {path}: not a readable law file ({e})")
        names = [f"{l.get('label', '?')} ({os.path.basename(p)})" for l, p in zip(laws, (a.law, a.against_law))]
        text += ("\nThe two laws' parameters side by side (`scripts/compare_with_paper.py --law ... --against-law ...`):\n\n"
                 + law_table(laws[0], laws[1], names[0], names[1]))
    if a.out:
        tmp = f"{a.out}.tmp.{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, a.out)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
