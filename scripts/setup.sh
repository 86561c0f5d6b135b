#!/usr/bin/env bash
# All set-up on a fresh Debian 12 machine, as root: the packages, the build of
# liggghts-mr (CMake, into build/), and a Python venv with the postprocess
# package. Safe to run again; it only does what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES="liggghts libliggghts-dev libopenmpi-dev openmpi-bin cmake g++ make
  libgtest-dev python3 python3-venv python3-pip python3-numpy python3-scipy
  python3-matplotlib python3-pytest python3-pytest-xdist python3-vtk9 chromium"

missing=""
for p in $APT_PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "== installing Debian packages:$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq $missing >/dev/null
fi

# Debian's python3 carries numpy/scipy/matplotlib/vtk; the venv sees them and
# adds the postprocess package (console command `mrpost`). First: the
# binary runs this venv's python for the decks' shell-outs (CMake's MR_PYTHON).
if [ -f postprocess/pyproject.toml ]; then
  if [ ! -x .venv/bin/python ]; then
    /usr/bin/python3 -m venv --system-site-packages .venv
  fi
  .venv/bin/python -m pip install -q --no-build-isolation --no-deps -e postprocess >/dev/null
  # the near-field finite elements (doc/near_field_fe.md): scikit-fem, gmsh's wheel and
  # meshio (the 3-D check reads gmsh's curved tetrahedra through it)
  .venv/bin/python -c "import skfem, gmsh, meshio" 2>/dev/null ||
    .venv/bin/python -m pip install -q "scikit-fem==12.0.2" "gmsh==4.15.2" "meshio==5.3.5" >/dev/null
fi

echo "== building liggghts-mr (build/)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" >/dev/null
echo "== set-up done: build/liggghts-mr"
