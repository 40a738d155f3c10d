#!/usr/bin/env bash
# Runs a Python script against LAMMPS (GRANULAR package, serial), installing LAMMPS
# from PyPI into a venv on first use, with Debian's libmpich12 (the wheel links
# libmpi.so.12, the MPICH ABI).
# Usage: bash core/bench/lammps.sh SCRIPT.py [ARGS...]
# The venv is $LAMMPS_VENV (default ~/.cache/tetherdem-lammps).
set -euo pipefail
venv=${LAMMPS_VENV:-$HOME/.cache/tetherdem-lammps}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import lammps' 2>/dev/null; then
  echo "installing LAMMPS into $venv (first use)" >&2
  if ! python3 -m venv "$venv" >&2; then
    # Debian's own python3 keeps venv in a separate package.
    (apt-get update -qq && apt-get install -y -qq python3-venv) >&2
    python3 -m venv "$venv" >&2
  fi
  "$venv/bin/pip" install -q lammps >&2
fi
if ! ldconfig -p | grep -q 'libmpich.so.12'; then
  (apt-get update -qq && apt-get install -y -qq libmpich12) >&2
fi
mkdir -p "$venv/mpilib"
ln -sf "$(ldconfig -p | awk '/libmpich.so.12 /{print $NF; exit}')" "$venv/mpilib/libmpi.so.12"
LD_LIBRARY_PATH="$venv/mpilib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" OMP_NUM_THREADS=1 \
  exec "$venv/bin/python" "$@"
