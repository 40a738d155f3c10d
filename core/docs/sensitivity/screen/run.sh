#!/usr/bin/env bash
# The sensitivity screen on the surrogate (core/docs/sensitivity.md): each unknown
# input moved one step from the study's value, alone, comparisons 1-3 (OC 1-6),
# beds 1-3, 5 s. One `tetherdem sweep` per input in OUT/NAME, resumed where it
# stopped (a session that ends mid-run loses at most one checkpoint interval).
# Usage: bash core/docs/sensitivity/screen/run.sh [OUT] [NAME ...]
#   default: out/sensitivity, every input below in this order
set -euo pipefail
cd "$(dirname "$0")/../../../.."
out=${1:-out/sensitivity}
shift || true
bin=${TETHERDEM:-target/release/tetherdem}
# NAME, then the --set options of its point (several keys: one point with all of them).
# The grains' modulus goes up only: the surrogate's grains are already 3x softer than
# the model's, and 10x softer than the model's overrun the overlap limit under the
# detectors (core/docs/surrogate.md), so the model's own E and 10x the surrogate's.
# The packing: one drop spot per grain (Visscher & Bolsterli's rule, bulk 0.58)
# against the study's four (0.60); a poured bed costs a full-bed DEM deposition of
# several seconds per seed, beyond the screen's budget.
inputs=(
  "tether-draped-lowest|tether.attach_below_equator_deg=90 tether.slack_m=0.1 tether.initial_shape=draped"
  "tangential-one-minus-nu|conventions.tangential_modulus=one_minus_nu"
  "start-gap-20mm|detectors.start_gap_m=0.02"
  "tether-lowest|tether.attach_below_equator_deg=90"
  "packing-loose|bed.drop_tries=1"
  "modulus-model|grains.material.youngs_modulus_pa=2.6e7"
  "start-gap-2mm|detectors.start_gap_m=0.002"
  "tether-diameter-8mm|tether.diameter_m=0.008"
  "start-rear-0.5m|detectors.start_from_rear_wall_m=0.5"
  "detector-friction-half|pairs.grain_detector.friction=0.6"
  "detector-rolling-half|pairs.grain_detector.rolling_friction=0.125"
  "restitution-0.5|pairs.grain_grain.restitution=0.5 pairs.grain_detector.restitution=0.5"
  "modulus-ten|grains.material.youngs_modulus_pa=8.67e7"
  "surface-rough-10mm|bed.roughness_m=0.01"
)
want=("$@")
for entry in "${inputs[@]}"; do
  name=${entry%%|*}
  if [ ${#want[@]} -gt 0 ] && [[ ! " ${want[*]} " == *" $name "* ]]; then continue; fi
  sets=()
  for kv in ${entry#*|}; do sets+=(--set "$kv"); done
  dir=$out/$name
  resume=()
  if [ -d "$dir/points" ]; then resume=(--resume); fi
  echo "== $name: ${entry#*|} ($(date -u +%H:%M:%S))"
  "$bin" sweep "${sets[@]}" --scale surrogate --oc 1-6 --seeds 3 --duration 5 \
    --jobs "${JOBS:-2}" --checkpoint-every 0.5 --cache "$out/bed-cache" \
    --out "$dir" "${resume[@]}" || echo "!! $name: the sweep failed (see above)"
done
