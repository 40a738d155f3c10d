#!/usr/bin/env bash
# Runs the surrogate candidates of core/docs/surrogate.md as `tetherdem paper` shards,
# one (condition, seed) per shard, each timed (OUT/<candidate>/ocN-seedK.time: user s,
# system s, wall s and peak KB, one line per sitting).
# Usage:
#   bash core/docs/surrogate/run.sh CANDIDATE "OCS" "SEEDS" DURATION [OUT]
# e.g. bash core/docs/surrogate/run.sh zone30-soft3 "1 2" "1 2 3" 3
#      bash core/docs/surrogate/run.sh surrogate "1 2 3 4 5 6" "1 2 3" 20 out/surrogate/20s
# CANDIDATE: one of the keys below (each a row of the report's candidates' table;
# `surrogate` is the shipped scale; `surrogate-draped-lowest` and
# `surrogate-taut-lowest` are it with the tether geometries that the sensitivity
# screen found to move the study's figures, for their 20 s runs). A shard already done is kept; a stopped one (the
# session ended, or SIGTERM) resumes from its last checkpoint (every 0.5 s).
set -euo pipefail
cd "$(dirname "$0")/../../.."
cand=$1; ocs=$2; seeds=$3; dur=$4; out=${5:-out/surrogate}
bin=${TETHERDEM_BIN:-target/release/tetherdem}  # a copy keeps long runs off rebuilds
declare -A keys=(
  [full]="--scale full"
  [surrogate]="--scale surrogate"
  [surrogate-draped-lowest]="--scale surrogate --set tether.attach_below_equator_deg=90 --set tether.slack_m=0.1 --set tether.initial_shape=draped"
  [surrogate-taut-lowest]="--scale surrogate --set tether.attach_below_equator_deg=90"
  [d10]="--scale full --set bed.depth_m=0.1"
  [d10-soft10]="--scale full --set bed.depth_m=0.1 --set grains.material.youngs_modulus_pa=2.6e6"
  [zone20]="--scale full --set active_zone.enabled=true --set active_zone.radius_m=0.2"
  [zone25]="--scale full --set active_zone.enabled=true --set active_zone.radius_m=0.25"
  [zone30-dt32]="--scale full --set active_zone.enabled=true --set active_zone.radius_m=0.3 --set time_step.rayleigh_fraction=0.32"
  [zone30-soft3]="--scale full --set active_zone.enabled=true --set active_zone.radius_m=0.3 --set grains.material.youngs_modulus_pa=8.67e6"
  [zone30-soft5]="--scale full --set active_zone.enabled=true --set active_zone.radius_m=0.3 --set grains.material.youngs_modulus_pa=5.2e6 --set time_step.dt_s=3e-4"
)
[ -n "${keys[$cand]+x}" ] || { echo "unknown candidate $cand (known: ${!keys[*]})" >&2; exit 2; }
for seed in $seeds; do
  for oc in $ocs; do
    dir="$out/$cand/oc$oc-seed$seed"
    if [ -f "$dir/manifest.json" ] && grep -q '"status": *"done"' "$dir/manifest.json"; then
      echo "$dir: done"; continue
    fi
    if [ -f "$dir/manifest.json" ]; then
      run=("$bin" paper --resume "$dir" --jobs 1)
    else
      # shellcheck disable=SC2086
      run=("$bin" paper --oc "$oc" --seed "$seed" --duration "$dur" ${keys[$cand]} \
        --jobs 1 --cache out/bed-cache --out "$dir")
    fi
    mkdir -p "$dir"
    /usr/bin/time -f "%U %S %e %M" -a -o "$out/$cand/oc$oc-seed$seed.time" "${run[@]}" \
      >> "$out/$cand/oc$oc-seed$seed.log" 2>&1 || echo "$dir: stopped (see its log)"
  done
done
