#!/bin/sh
# Runs a 2D scene on one MPI rank and on two (mpirun) and checks that the answers agree to the solver
# tolerance: the surface velocity, the flux and the L2 error, relative 1e-8.
# usage: mpi_same_answer.sh VIBRHEO SCENE
set -eu
vibrheo=$1
scene=$2
command -v mpirun >/dev/null || { echo "mpirun not found (Debian: openmpi-bin)"; exit 1; }
# Root in CI containers: Open MPI refuses to run as root unless told; --oversubscribe for 1-core machines.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
one=$("$vibrheo" fem --config "$scene" --json)
two=$(mpirun --oversubscribe -np 2 "$vibrheo" fem --config "$scene" --json)
python3 - "$one" "$two" <<'PY'
import json, sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
assert a["ranks"] == 1 and b["ranks"] == 2, (a["ranks"], b["ranks"])
assert a["converged"] and b["converged"]
for key in ("surface_velocity", "flux", "l2_error", "max_speed"):
    x, y = a[key], b[key]
    rel = abs(x - y) / max(abs(x), 1e-300)
    print(f"{key}: 1 rank {x:.12g}, 2 ranks {y:.12g}, relative difference {rel:.2e}")
    assert rel < 1e-8, key
assert a["n_dofs"] == b["n_dofs"]
print("same answer on 1 and 2 ranks")
PY
