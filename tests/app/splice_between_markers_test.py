#!/usr/bin/env python3
"""scripts/splice_between_markers.py: the text between a document's markers is replaced, the rest and the
document itself are left as they were, and a document without the markers is refused with its name.

Usage: splice_between_markers_test.py --script splice_between_markers.py
"""
import argparse
import os
import subprocess
import sys
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--script", required=True)
a = ap.parse_args()
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


with tempfile.TemporaryDirectory() as tmp:
    doc, table, out = (os.path.join(tmp, n) for n in ("doc.md", "table.md", "out.md"))
    original = ("# Title\n\nbefore\n\n<!-- scenes:begin (scripts/x.sh) -->\n| old |\n<!-- scenes:end -->\n\nafter\n"
                "<!-- other:begin -->\nkept\n<!-- other:end -->\n")
    with open(doc, "w") as f:
        f.write(original)
    with open(table, "w") as f:
        f.write("| new |\n|---|\n")
    r = subprocess.run([sys.executable, a.script, doc, table, out, "scenes"], capture_output=True, text=True)
    check(r.returncode == 0, f"exit {r.returncode}: {r.stderr}")
    got = open(out).read() if os.path.exists(out) else ""
    check(got == original.replace("| old |\n", "| new |\n|---|\n"), f"spliced text:\n{got}")
    check(open(doc).read() == original, "the document itself is untouched")
    # Splicing the same table again changes nothing (the docs regenerate byte-identically).
    r = subprocess.run([sys.executable, a.script, out, table, doc + ".2", "scenes"], capture_output=True, text=True)
    check(r.returncode == 0 and open(doc + ".2").read() == got, "splicing twice is idempotent")
    # Missing markers: refused, naming the document and the markers, nothing written.
    r = subprocess.run([sys.executable, a.script, doc, table, out + ".3", "comparison"], capture_output=True, text=True)
    check(r.returncode != 0 and doc in r.stderr and "comparison:begin" in r.stderr and not os.path.exists(out + ".3"),
          f"missing markers: rc {r.returncode}, {r.stderr}")
    # An end marker before the begin marker does not count.
    with open(doc, "w") as f:
        f.write("<!-- scenes:end -->\n<!-- scenes:begin -->\n")
    r = subprocess.run([sys.executable, a.script, doc, table, out + ".4", "scenes"], capture_output=True, text=True)
    check(r.returncode != 0 and not os.path.exists(out + ".4"), "markers out of order are refused")

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("ok")
