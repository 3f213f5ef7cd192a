#!/usr/bin/env python3
"""Puts a generated text into a document between two marker lines (the tables the docs keep generated).

Usage: splice_between_markers.py DOC TEXT OUT NAME

DOC is read, TEXT's content replaces whatever lies between DOC's markers "<!-- NAME:begin (...) -->" and
"<!-- NAME:end -->" (the begin marker's note is kept), and the result is written to OUT; DOC itself is not
touched, so the caller moves OUT into place when every step succeeded. A DOC without both markers is refused.
Only the Python standard library is used.
"""
import re
import sys

if len(sys.argv) != 5:
    sys.exit(__doc__.strip().splitlines()[2])
doc, text_path, out, name = sys.argv[1:]
text = open(doc).read()
table = open(text_path).read()
begin = re.search(r"<!-- " + re.escape(name) + r":begin[^>]*-->", text)
end = "<!-- " + name + ":end -->"
if not begin or end not in text[begin.end():]:
    sys.exit(f"error: {doc} lacks the {name} markers (<!-- {name}:begin ... --> and {end})")
tail = text[begin.end():].split(end, 1)[1]
with open(out, "w") as f:
    f.write(text[:begin.end()] + "\n" + table + end + tail)
