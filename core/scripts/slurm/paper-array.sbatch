#!/usr/bin/env bash
# The study as a Slurm job array: one array task per (operating condition, bed
# seed), each a tetherdem shard in $OUT/runs/oc{N}-seed{K}. Requeue-friendly: a task
# that finds its shard's manifest resumes it from its last checkpoint (a shard already
# done is left as it is). Slurm's warning before the time limit (--signal) reaches
# the run, which stops after its step, writes a checkpoint and exits with 143; with
# TETHERDEM_REQUEUE=1 the task then requeues itself to carry on.
#
# Settings (environment, exported by sbatch):
#   TETHERDEM  the binary (default: tetherdem on PATH)
#   OUT        the study folder (default: out/study)
#   OCS        conditions, space-separated (default: "1 2 3 4 5 6")
#   SEEDS      number of bed seeds, 1..K (default: 1)
#   SCALE      reduced, calibrated, full or surrogate (default: full)
#   DURATION   simulated seconds (default: the preset's 20 s)
#   CACHE      shared bed cache (default: $OUT/bed-cache)
#   EXTRA      further `tetherdem paper` options, e.g. "--checkpoint-every 1"
#
# Submit with the array size that matches, and the merge after it:
#   OCS="1 2 3 4 5 6" SEEDS=5 OUT=$PWD/study \
#     sbatch --array=0-29 core/scripts/slurm/paper-array.sbatch
#   OUT=$PWD/study sbatch --dependency=afterany:<array job id> core/scripts/slurm/merge.sbatch
#
#SBATCH --job-name=tetherdem
#SBATCH --array=0-5
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --signal=TERM@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=tetherdem-%A_%a.log
set -euo pipefail

TETHERDEM=${TETHERDEM:-tetherdem}
OUT=${OUT:-out/study}
SCALE=${SCALE:-full}
SEEDS=${SEEDS:-1}
CACHE=${CACHE:-$OUT/bed-cache}
read -r -a ocs <<< "${OCS:-1 2 3 4 5 6}"
task=${SLURM_ARRAY_TASK_ID:?run this as a job array (sbatch --array=...)}
n=$(( ${#ocs[@]} * SEEDS ))
if (( task >= n )); then
    echo "array task $task: only $n runs (${#ocs[@]} conditions x $SEEDS seeds); nothing to do"
    exit 0
fi
oc=${ocs[$(( task % ${#ocs[@]} ))]}
seed=$(( task / ${#ocs[@]} + 1 ))
dir=$OUT/runs/oc$oc-seed$seed
mkdir -p "$OUT/runs"

if [[ -f $dir/manifest.json ]]; then
    cmd=("$TETHERDEM" paper --resume "$dir")
else
    cmd=("$TETHERDEM" paper --scale "$SCALE" --oc "$oc" --seed "$seed" --out "$dir" --cache "$CACHE")
    [[ -n ${DURATION:-} ]] && cmd+=(--duration "$DURATION")
    # shellcheck disable=SC2206 # EXTRA is a list of options
    [[ -n ${EXTRA:-} ]] && cmd+=($EXTRA)
fi
echo "array task $task: OC$oc seed $seed: ${cmd[*]}"
# Under srun, so that `scancel --signal` and --signal reach the run itself.
status=0
srun --ntasks=1 "${cmd[@]}" || status=$?
if (( status == 143 || status == 130 )) && [[ ${TETHERDEM_REQUEUE:-0} == 1 ]]; then
    echo "array task $task: interrupted; requeueing to resume"
    scontrol requeue "${SLURM_ARRAY_JOB_ID}_${task}"
fi
exit "$status"
