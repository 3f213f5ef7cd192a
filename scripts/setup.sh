#!/usr/bin/env bash
# vibrheo set-up on a fresh Debian 12 machine, as root (or with sudo):
#   scripts/setup.sh run    install what is missing, build (Release), run the main job on its embedded default
#   scripts/setup.sh test   install what is missing, build (Release), run the whole test suite through ctest
# Idempotent: packages already installed are not touched, the build is incremental.
set -euo pipefail

mode=${1:-}
case "$mode" in
  run|test) ;;
  *) echo "usage: $0 run|test" >&2; exit 2 ;;
esac

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=scripts/install_packages.sh
source "$root/scripts/install_packages.sh"
build=${VIBRHEO_BUILD_DIR:-$root/build}

# Debian packages the project builds and tests with (docs/dependencies.md says why each is here).
packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libboost-math-dev libdeal.ii-dev libsundials-dev libnlopt-dev libnlopt-cxx-dev libhwy-dev
  libhdf5-openmpi-dev catch2 libcli11-dev libtomlplusplus-dev libfmt-dev nlohmann-json3-dev
  python3-matplotlib python3-h5py python3-numpy openmpi-bin lammps
)

install_packages setup "${packages[@]}"

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON >/dev/null
cmake --build "$build" --parallel "$jobs"

if [ "$mode" = run ]; then
  # The main job on its embedded default scene (the paper's field example as a shallow-fault column):
  # report.md, summary.json, CSV data and PNG plots in ./vibrheo-report/ (VIBRHEO_OUT to change it).
  exec "$build/app/vibrheo" run --out "${VIBRHEO_OUT:-vibrheo-report}"
else
  exec ctest --test-dir "$build" --output-on-failure --parallel "$jobs"
fi
