#!/usr/bin/env bash
# The surrogate's whole-run validation of core/docs/surrogate.md: 20 s shards of
# `tetherdem paper --scale surrogate`, one (condition, seed) each, timed (CPU s in
# OUT/ocN-seedK.time, one line per sitting). A shard already done is kept; a stopped
# one (the session ended, or SIGTERM) resumes from its last checkpoint (every 0.5 s).
# Usage:
#   bash core/docs/surrogate/validate.sh "OC:SEED ..." [OUT] [DURATION]
# e.g. bash core/docs/surrogate/validate.sh "1:1 2:1 1:2 2:2" out/surrogate/surrogate-20s
# then: python3 core/docs/surrogate/whole_run.py OUT
set -euo pipefail
cd "$(dirname "$0")/../../.."
items=$1; out=${2:-out/surrogate/surrogate-20s}; dur=${3:-20}
bin=target/release/tetherdem
for item in $items; do
  oc=${item%%:*}; seed=${item##*:}
  dir="$out/oc$oc-seed$seed"
  if [ -f "$dir/manifest.json" ] && grep -q '"status": *"done"' "$dir/manifest.json"; then
    echo "$dir: done"; continue
  fi
  if [ -f "$dir/manifest.json" ]; then
    run=("$bin" paper --resume "$dir" --jobs 1)
  else
    run=("$bin" paper --scale surrogate --oc "$oc" --seed "$seed" --duration "$dur" \
      --jobs 1 --cache out/bed-cache --out "$dir")
  fi
  mkdir -p "$dir"
  /usr/bin/time -f "%U %S %e %M" -a -o "$out/oc$oc-seed$seed.time" "${run[@]}" \
    >> "$out/oc$oc-seed$seed.log" 2>&1 || echo "$dir: stopped (see its log)"
done
