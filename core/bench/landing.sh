#!/usr/bin/env bash
# The LAMMPS landing cross-check: the same landings run in tetherdem (with LAMMPS's
# conventions, core/bench/landing.toml) and in LAMMPS (GRANULAR package, serial,
# landing_lammps.py), compared on each detector's first impact (landing_compare.py):
#   1. each detector on one fixed grain (dt 1e-5 s): within 1e-5;
#   2. both detectors on a settled reduced bed at (0.3, -0.1) and (0.1, -0.1) m/s
#      (dt 1e-4 s): within 2 % on contact duration, rebound velocity and speed kept,
#      or within twice what tetherdem itself gives with its step changed by ±1e-4
#      (relative), where that is larger: the landing is chaotic.
# Installs LAMMPS on first use (lammps.sh). Usage: bash core/bench/landing.sh [WORK]
set -euo pipefail
cd "$(dirname "$0")/../.."
work=${1:-target/lammps-landing}
mkdir -p "$work"
here=core/bench
scen=$here/landing.toml
cargo build --release -q -p tetherdem-cli
td=target/release/tetherdem
radius=0.1
gravity=-0.01
passed=0
failed=0

# tetherdem on BED with VELOCITY, DT and DURATION into OUT.
td_run() {
  local bed=$1 vel=$2 dt=$3 dur=$4 out=$5
  "$td" run "$scen" --grains "$bed" --dt "$dt" --duration "$dur" \
    --set "output_interval_s=$dt" --set "detectors.velocity_m_s=$vel" \
    --out "$out" > "$out.log" 2>&1 || { cat "$out.log"; return 1; }
}

# Runs tetherdem and LAMMPS on BED with VELOCITY, DT and DURATION, then compares;
# with PERTURB, tetherdem runs twice more with its step changed by ±1e-4.
case_run() {
  local name=$1 bed=$2 vel=$3 dt=$4 dur=$5 tol=$6 perturb=${7:-}
  echo "== $name: detectors at $vel m/s, dt $dt s, $dur s"
  td_run "$bed" "$vel" "$dt" "$dur" "$work/$name"
  local extra=()
  if [ -n "$perturb" ]; then
    for f in 1.0001 0.9999; do
      td_run "$bed" "$vel" "$(python3 -c "print($dt * $f)")" "$dur" "$work/$name-dt$f"
      extra+=("$work/$name-dt$f/detectors.csv")
    done
  fi
  # LAMMPS reads the same scenario, with this case's velocity from tetherdem's first row.
  bash $here/lammps.sh $here/landing_lammps.py "$scen" "$bed" "$work/$name/detectors.csv" \
    "$work/$name/lammps.csv" "$dt" "$dur"
  python3 $here/landing_compare.py "$work/$name/detectors.csv" "$work/$name/lammps.csv" \
    "$bed" "$radius" "$gravity" "$tol" "${extra[@]}" && passed=$((passed + 1)) || failed=$((failed + 1))
}

# 1. One fixed grain under each detector (x = 0.3 m, z = W/2 ± 0.35 m).
python3 - "$work/one_grain.csv" <<'PY'
import sys
r = 0.025
with open(sys.argv[1], "w") as f:
    f.write("x,y,z,radius,vx,vy,vz,wx,wy,wz,fixed\n")
    for z in (0.2, 0.9):
        f.write(f"0.3,{r},{z},{r},0,0,0,0,0,0,1\n")
PY
case_run one_grain "$work/one_grain.csv" "[0.05,-0.1,0]" 1e-5 0.15 1e-5

# 2. A settled bed, without its tangential histories (LAMMPS cannot load them).
"$td" bed "$scen" --out "$work/bed_with_histories.csv" > "$work/bed.log" 2>&1 || { cat "$work/bed.log"; exit 1; }
cp "$work/bed_with_histories.csv" "$work/bed.csv"
case_run bed_vx300 "$work/bed.csv" "[0.3,-0.1,0]" 1e-4 0.6 0.02 perturb
case_run bed_vx100 "$work/bed.csv" "[0.1,-0.1,0]" 1e-4 0.6 0.02 perturb
echo "landing cross-check against LAMMPS: $passed passed, $failed failed"
[ "$failed" = 0 ]
