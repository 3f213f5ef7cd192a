"""Shared by the scripts that print law forms (compare_with_paper.py, plot_law_forms.py): a form's name as the
choices that differ from the paper's form. Names only: no physics."""

PAPER_CHOICES = {"gates": "multiply", "beta": "constant", "mu_s0": "constant", "rate": "independent", "f_gate": "fixed",
                 "onset": "Gamma"}


def changed_choices(name):
    """The "key=value" parts of a form name (vibrheo's `gates=...,beta=...,mu_s0=...,rate=...,f_gate=...,onset=...`) that are not the
    paper's choice; [] for the paper's form."""
    parts = [kv for kv in name.split(",") if "=" in kv]
    return [kv for kv in parts if kv.split("=", 1)[1] != PAPER_CHOICES.get(kv.split("=", 1)[0])]
