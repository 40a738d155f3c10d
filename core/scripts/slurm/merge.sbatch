#!/usr/bin/env bash
# Merges the shards of a study run by paper-array.sbatch into $OUT: comparison.json,
# comparison.md, plots/ and the per-run time series, the same bytes as one
# `tetherdem paper` run. Submit it to start after the array, whatever its tasks did
# (missing and failed runs are listed in comparison.md and fail this job):
#   OUT=$PWD/study sbatch --dependency=afterany:<array job id> core/scripts/slurm/merge.sbatch
#
# Settings (environment): TETHERDEM (the binary), OUT (the study folder).
#
#SBATCH --job-name=tetherdem-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=tetherdem-merge-%j.log
set -euo pipefail

TETHERDEM=${TETHERDEM:-tetherdem}
OUT=${OUT:-out/study}
srun --ntasks=1 "$TETHERDEM" compare "$OUT/runs" --out "$OUT"
