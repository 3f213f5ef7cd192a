#!/usr/bin/python3
"""ctest: every bad input of docs/reliability.md's table gets one short message, exit 2, nothing on stdout and no
file left under a final name.

    tests/app/bad_inputs_test.py --vibrheo EXE --root REPO --work DIR [--table]

Each case runs `vibrheo` on a bad input made in DIR and checks: exit code 2; stdout empty; stderr one line starting
"error: " that contains the case's expected text (a second line only for command-line parse errors: the --help
hint); and the output paths the case names do not exist afterwards. --table prints the cases as the markdown table
of docs/reliability.md. Needs python3 (h5py for the dataset cases: skipped without it).
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import time

failures = []
rows = []


def run(exe, args, cwd, timeout=120):
    return subprocess.run([exe] + args, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def case(exe, cwd, what, args, expect, absent=(), hint_ok=False):
    r = run(exe, args, cwd)
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    ok = (r.returncode == 2 and r.stdout == "" and lines and lines[0].startswith("error: ") and expect in lines[0]
          and (len(lines) == 1 or (hint_ok and len(lines) == 2)) and len(lines[0]) < 500)
    gone = [p for p in absent if os.path.exists(os.path.join(cwd, p))]
    ok = ok and not gone
    print(("ok" if ok else "FAILED") + f": {what}: exit {r.returncode}, stderr: {r.stderr.strip()[:300]!r}"
          + (f", stdout: {r.stdout[:100]!r}" if r.stdout else "") + (f", left behind: {gone}" if gone else ""))
    if not ok:
        failures.append(what)
    rows.append((what, "vibrheo " + " ".join(args), lines[0] if lines else ""))


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vibrheo", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args()
    exe, root, w = os.path.abspath(a.vibrheo), os.path.abspath(a.root), os.path.abspath(a.work)
    shutil.rmtree(w, ignore_errors=True)
    os.makedirs(os.path.join(w, "adir"))
    ex = os.path.join(root, "examples")

    # 1. A directory where a file is expected.
    case(exe, w, "sweep file is a directory", ["sweep", "--config", "adir", "--out", "X"], "is a directory", ["X"])
    case(exe, w, "FEM scene is a directory", ["fem", "--config", "adir", "--out", "F"], "is a directory", ["F"])
    case(exe, w, "dem config is a directory", ["dem", "run", "--config", "adir"], "is a directory")
    case(exe, w, "run scene is a directory", ["run", "adir", "--out", "R"], "is a directory", ["R"])
    case(exe, w, "law file is a directory", ["law", "--law", "adir"], "is a directory")
    case(exe, w, "dataset is a directory", ["fit", "adir", "--out", "law.json"], "is a directory", ["law.json"])
    # 2. Unbounded sizes.
    scene = open(os.path.join(ex, "fem", "fault-gouge.toml")).read()
    write(os.path.join(w, "outputs.toml"), scene.replace("output_every = 0.002", "output_every = 1e-12"))
    case(exe, w, "FEM outputs every 1e-12 s", ["fem", "--config", "outputs.toml", "--out", "F"], "implies", ["F"])
    run_scene = open(os.path.join(ex, "scenarios", "shallow-fault.toml")).read()
    write(os.path.join(w, "duration.toml"), run_scene.replace("duration = 5.0", "duration = 1e12"))
    case(exe, w, "run scene motion.duration 1e12 s", ["run", "duration.toml", "--out", "R"], "motion.duration", ["R"])
    write(os.path.join(w, "after.toml"), run_scene.replace("after = 2.0", "after = 1e12"))
    case(exe, w, "run scene fem.after 1e12 s", ["run", "after.toml", "--out", "R"], "fem.after", ["R"])
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    if mem < 1e8 * 500:
        case(exe, w, "dem run with 1e8 grains (more memory than the machine)",
             ["dem", "run", "--n-particles", "100000000", "--out", "big.h5"], "GiB", ["big.h5"])
    case(exe, w, "dem run strain x samples-per-strain of 1e10", ["dem", "run", "--strain", "1e4",
                                                                  "--samples-per-strain", "1e6"], "implies")
    # 4. Third-party errors.
    write(os.path.join(w, "bad.msh"), "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\ngarbage\n")
    slope = open(os.path.join(ex, "fem", "slope-2d.toml")).read()
    import re
    mesh_scene = re.sub(r"(?ms)^\[geometry\].*?(?=^\[)", '[geometry]\nkind = "mesh"\nfile = "bad.msh"\n\n', slope)
    write(os.path.join(w, "mesh.toml"), mesh_scene)
    case(exe, w, "a corrupt Gmsh file", ["fem", "--config", "mesh.toml", "--out", "F"], "geometry.file", ["F"])
    law = open(os.path.join(root, "data", "reference-law.json")).read()
    huge = re.sub(r'"mu_s0": [-+0-9.eE]+', '"mu_s0": 1e999', law, count=1)
    if huge == law:
        sys.exit("FAILED: data/reference-law.json has no \"mu_s0\": number to overflow")
    write(os.path.join(w, "huge.json"), huge)
    case(exe, w, "a law file with 1e999", ["law", "--law", "huge.json"], "out of range (1e999) at line")
    # 6. Flags that would be ignored.
    case(exe, w, "Gamma without A-tilde", ["dem", "run", "--Gamma", "10"], "Gamma")
    case(exe, w, "f-tilde without A-tilde", ["dem", "run", "--f-tilde", "0.5"], "f-tilde")
    case(exe, w, "A-tilde with Gamma 0", ["dem", "run", "--A-tilde", "0.1", "--Gamma", "0"], "Gamma")
    case(exe, w, "a strain too short for the statistics", ["dem", "run", "--strain", "0.01"], "strain")
    case(exe, w, "predict with Gamma and no A-tilde", ["predict", "shear-cell", "--Gamma", "10"], "Gamma")
    case(exe, w, "predict with both H and n-particles", ["predict", "shear-cell", "--H", "20", "--n-particles",
                                                         "1000"], "one of them")
    case(exe, w, "predict a frictional cell with the frictionless law", ["predict", "shear-cell", "--mu-g", "0.5"],
         "allowed: 0")
    case(exe, w, "incline without a tilt", ["dem", "run", "--scene", "incline"], "theta")
    case(exe, w, "incline with a shear-cell input", ["dem", "run", "--scene", "incline", "--theta", "10", "--strain", "1"],
         "strain")
    case(exe, w, "shear cell with an incline input", ["dem", "run", "--theta", "10"], "theta")
    case(exe, w, "unknown scene", ["dem", "run", "--scene", "hopper"], "scene")
    case(exe, w, "incline too steep", ["dem", "run", "--scene", "incline", "--theta", "75"], "theta")
    case(exe, w, "shaken incline without Gamma-g", ["dem", "run", "--scene", "incline", "--theta", "10", "--A-tilde",
                                                     "0.1"], "Gamma-g")
    case(exe, w, "predict incline without a tilt", ["predict", "incline"], "theta")
    case(exe, w, "predict a frictional incline", ["predict", "incline", "--theta", "20", "--mu-g", "0.5"], "mu-g")
    case(exe, w, "dem profile of a directory", ["dem", "profile", "adir"], "is a directory")
    case(exe, w, "dem profile of a law file", ["dem", "profile", os.path.join(root, "data", "reference-law.json")],
         "not an HDF5 file")
    # 7. Checkpoints and records.
    small = ["dem", "run", "--n-particles", "200", "--L", "5", "--I", "1e-2", "--steps-per-collision", "25",
             "--threads", "1"]
    p = subprocess.Popen([exe] + small + ["--strain", "20", "--out", "c.h5", "--checkpoint-every", "0.02"], cwd=w,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ckpt = os.path.join(w, "c.h5.checkpoint")
    t0 = time.time()
    while time.time() - t0 < 60 and not os.path.exists(ckpt):
        time.sleep(0.05)
    first = os.path.getmtime(ckpt) if os.path.exists(ckpt) else 0
    while time.time() - t0 < 60 and os.path.exists(ckpt) and os.path.getmtime(ckpt) == first:
        time.sleep(0.05)
    time.sleep(1.0)
    # A second run onto the same record while the first holds it.
    case(exe, w, "two dem runs onto one --out", small + ["--strain", "0.2", "--out", "c.h5"], "another vibrheo process")
    p.send_signal(signal.SIGKILL)
    p.wait()
    if not os.path.exists(ckpt):
        print("FAILED: the killed run left no checkpoint")
        failures.append("checkpoint")
    else:
        shutil.copy(ckpt, ckpt + ".good")
        case(exe, w, "resume with a strain below the checkpoint's", small + ["--strain", "0.04", "--out", "c.h5",
                                                                           "--resume"], "beyond this run's strain",
             ["c.h5"])
        data = bytearray(open(ckpt, "rb").read())
        data[len(data) // 2] ^= 0x10
        open(ckpt, "wb").write(bytes(data))
        case(exe, w, "resume from a checkpoint with one flipped bit", small + ["--strain", "20", "--out", "c.h5",
                                                                             "--resume"], "checksum", ["c.h5"])
        write(ckpt, "garbage")
        case(exe, w, "resume from a corrupt checkpoint", small + ["--strain", "20", "--out", "c.h5", "--resume"],
             "not a vibrheo shear-cell checkpoint", ["c.h5"])
        shutil.copy(ckpt + ".good", ckpt)
        case(exe, w, "resume with other inputs", small + ["--en", "0.7", "--strain", "20", "--out", "c.h5", "--resume"],
             "en", ["c.h5"])
    os.makedirs(os.path.join(w, "sw", "runs"))
    case(exe, w, "dataset build onto its own records", ["dataset", "build", "sw", "--out", "sw/runs/x.h5"],
         "folder of the run records", ["sw/runs/x.h5"])
    # 7b. The LAMMPS engine: options that need it, and a contact law its decks cannot reproduce.
    tiny = ('[sweep]\nname = "t"\n\n[cell]\nn_particles = 100\nL = 4\nI = 1e-2\nstrain = 0.1\n'
            'steps_per_collision = 25\n')
    write(os.path.join(w, "tiny.toml"), tiny + '\n[[grid]]\nA_tilde = 0\n')
    case(exe, w, "sweep --lmp without --engine lammps", ["sweep", "--config", "tiny.toml", "--out", "S", "--lmp", "lmp"],
         "--engine lammps", ["S"])
    write(os.path.join(w, "hertz.toml"), tiny + 'contact = "hertz"\ne_n = 0.05\n\n[[grid]]\nA_tilde = 0\n')
    case(exe, w, "sweep --engine lammps of Hertz grains at e_n 0.05 (beyond Tsuji's damping)",
         ["sweep", "--config", "hertz.toml", "--out", "S", "--engine", "lammps"], "contact.e_n", ["S"])
    # 8. Exit codes.
    case(exe, w, "dataset build of a missing folder", ["dataset", "build", "nowhere", "--out", "d.h5"],
         "does not exist", ["d.h5"])
    case(exe, w, "fit --seed -1", ["fit", os.path.join(root, "data", "reference-dataset.h5"), "--out", "l.json",
                                   "--seed", "-1"], "seed", ["l.json"])
    case(exe, w, "an unknown command", ["frobnicate"], "unknown command 'frobnicate'", hint_ok=True)
    old = os.path.join(root, "tests", "calibration", "data", "dataset-format-1.h5")
    case(exe, w, "fit on a dataset in HDF5's original format (format 1)", ["fit", old, "--out", "l.json"],
         "superblock version 0", ["l.json"])
    shutil.copy(old, os.path.join(w, "old.h5"))
    case(exe, w, "dataset upgrade of a missing file", ["dataset", "upgrade", "none.h5", "--out", "new.h5"],
         "none.h5", ["new.h5"])
    case(exe, w, "dataset upgrade onto its input", ["dataset", "upgrade", "old.h5", "--out", "old.h5"],
         "names the input file", [])
    # 5. A dataset with a NaN or a negative error.
    try:
        import h5py
        import numpy as np
        for what, col, value, expect in [("a NaN mu in the dataset", "mu", float("nan"), "mu = nan"),
                                         ("a negative mu_stderr", "mu_stderr", -0.01, "mu_stderr = -0.01")]:
            path = os.path.join(w, f"{col}.h5")
            shutil.copy(os.path.join(root, "data", "reference-dataset.h5"), path)
            with h5py.File(path, "r+") as f:
                v = f["table/" + col][:]
                v[5] = value
                f["table/" + col][...] = v
            case(exe, w, what, ["fit", f"{col}.h5", "--out", "l.json"], expect, ["l.json"])
    except ImportError:
        print("skipped: the dataset cases need h5py")
    if a.table:
        print("\n| bad input | command | what vibrheo says (exit 2) |\n|---|---|---|")
        for what, cmd, msg in rows:
            print(f"| {what} | `{cmd[:90]}` | {msg.replace('|', '/')[:220]} |")
    if failures:
        print(f"{len(failures)} cases failed: {failures}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
