#!/usr/bin/env bash
# Merges the study's 20 s surrogate shards of beds SEEDS (run by
# core/docs/surrogate/run.sh) into core/docs/over-beds/: comparison.md and .json
# (metrics over beds, ranges, findings' fractions with their intervals, the figures
# at 5, 10 and 15 s), the plots (comparison plots of the first bed, each
# condition's fan over beds), cpu.csv (every shard's CPU time) and figures.csv (every
# run's first impact and hops).
# Usage: bash core/docs/over-beds/make.sh [SHARDS] ["SEEDS"] [DEST]
#   default: out/surrogate/20s/surrogate "1 2 3" core/docs/over-beds (another DEST
#   for another geometry's study, e.g. core/docs/over-beds-draped)
set -euo pipefail
cd "$(dirname "$0")/../../.."
src=${1:-out/surrogate/20s/surrogate}
seeds=${2:-1 2 3}
dirs=()
for k in $seeds; do
  for oc in 1 2 3 4 5 6; do
    # A run not started yet is listed as missing in comparison.md.
    if [ -f "$src/oc$oc-seed$k/manifest.json" ]; then dirs+=("$src/oc$oc-seed$k"); fi
  done
done
out=out/over-beds
rm -rf "$out"
# It exits 1 when a run is missing or unfinished, after writing the others' tables.
target/release/tetherdem compare "${dirs[@]}" --out "$out" \
  || echo "(not every run is done: comparison.md lists the missing ones)"
dest=${3:-core/docs/over-beds}
mkdir -p "$dest"
rm -rf "$dest/plots"
cp "$out/comparison.md" "$out/comparison.json" "$dest/"
cp -r "$out/plots" "$dest/"
python3 - "$src" "$dest" $seeds <<'PY'
import csv, json, os, sys
src, dest, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
rows, figs = [], []
for k in seeds:
    for oc in range(1, 7):
        name = f"oc{oc}-seed{k}"
        t = os.path.join(src, name + ".time")
        user = sys_s = wall = 0.0
        if os.path.exists(t):
            # One line per sitting ("Command terminated by signal" lines are
            # skipped: a sitting killed by the session's end is not timed).
            for line in open(t):
                p = line.split()
                try:
                    user += float(p[0]); sys_s += float(p[1]); wall += float(p[2])
                except (IndexError, ValueError):
                    pass
        mp = os.path.join(src, name, "manifest.json")
        if not os.path.exists(mp):
            continue
        m = json.load(open(mp))
        rows.append([oc, k, round(user + sys_s, 1), round(wall, 1), m["steps"], m["status"]])
        for d, e in zip("ab", m.get("events") or []):
            figs.append([oc, k, d, e.get("first_restitution"), e.get("first_speed_kept"), e.get("hops"), e.get("first_wall_s"), e.get("first_wall")])
with open(os.path.join(dest, "cpu.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["oc", "seed", "cpu_s", "wall_s", "steps", "status"])
    w.writerows(rows)
with open(os.path.join(dest, "figures.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["oc", "seed", "detector", "first_impact_restitution", "first_impact_speed_kept", "hops", "first_wall_s", "first_wall"])
    w.writerows(figs)
total = sum(r[2] for r in rows)
print(f"{len(rows)} shards, {total:.0f} CPU s ({total / 3600:.2f} CPU-h), {total / len(rows):.0f} CPU s a shard")
PY
