"""One way for the study scripts to ask the vibrheo command for a JSON answer, and to hand back their text.

vibrheo_json(exe, args) runs `exe args...` and returns its parsed stdout, or exits with one line naming the
command, its exit code and its message. write_text(text, out) writes `text` to the file `out` atomically, or to
stdout when `out` is empty.
"""
import json
import os
import subprocess
import sys


def vibrheo_json(exe, args):
    p = subprocess.run([exe] + args, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"error: {' '.join([exe] + args)}: exit {p.returncode}: {p.stderr.strip()}")
    return json.loads(p.stdout)


def write_text(text, out):
    if out:
        tmp = f"{out}.tmp.{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, out)
    else:
        sys.stdout.write(text)
