"""The JSON of `vibrheo fit --json`, as the plot scripts read it: one load-and-check for all of them.

load_fit(path, keys, what) returns the parsed object and the values of `keys`, or exits with one line naming the
file, what it should have been (`what`, e.g. "`vibrheo fit --json`") and why (unreadable, not JSON, a missing
key).
"""
import json
import sys


def load_fit(path, keys, what="`vibrheo fit --json`"):
    try:
        with open(path) as f:
            fit = json.load(f)
        return fit, [fit[k] for k in keys]
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"error: {path}: not the JSON of {what} ({e})")
