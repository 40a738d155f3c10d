#!/usr/bin/env bash
# Reproduces core/docs/tether-soil.md: the study's comparisons on each tether
# geometry, over three beds, on the calibrated and reduced presets (20 s), and
# comparison 1 on the full bed (first 3 s, seed 1). Usage:
#   bash core/docs/tether-soil/run.sh [calibrated|reduced|full] [OUT] [GEOMETRIES]
# GEOMETRIES: space-separated names (default: all five; at full scale the equatorial
# tether's first 3 s are those of core/docs/full-scale/oc1.csv and oc2.csv).
# Each (preset, geometry) is one `tetherdem paper` study in OUT/<preset>/<geometry>;
# a stopped study resumes with `tetherdem paper --resume OUT/<preset>/<geometry>`.
set -euo pipefail
cd "$(dirname "$0")/../../.."
scale=${1:-calibrated}
out=${2:-out/tether-soil}
bin=target/release/tetherdem
cargo build --release -q -p tetherdem-cli
declare -A geometry=(
  [equator]=""
  [lowest]="--set tether.attach_below_equator_deg=90"
  [draped-lowest]="--set tether.attach_below_equator_deg=90 --set tether.slack_m=0.1 --set tether.initial_shape=draped"
  [draped-equator]="--set tether.slack_m=0.1 --set tether.initial_shape=draped"
  [draped-lowest-rest]="--set tether.attach_below_equator_deg=90 --set tether.slack_m=0.1 --set tether.initial_shape=draped --set tether.initial_velocity=rest"
)
case "$scale" in
  full) extra=(--oc 1,2 --seeds 1 --duration 3) ;;
  reduced) extra=(--oc 1,2 --seeds 3) ;;
  *) extra=(--oc 1-6 --seeds 3) ;;
esac
for g in ${3:-equator lowest draped-lowest draped-equator draped-lowest-rest}; do
  dir="$out/$scale/$g"
  if [ -f "$dir/comparison.json" ]; then echo "$dir: done"; continue; fi
  # shellcheck disable=SC2086
  "$bin" paper --scale "$scale" "${extra[@]}" ${geometry[$g]} --out "$dir" \
    --cache out/bed-cache
done
