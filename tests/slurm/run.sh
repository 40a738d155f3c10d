#!/usr/bin/env bash
# The Slurm scripts on a real single-node Slurm cluster on localhost: installs
# Debian's slurm and munge when missing, starts munged, slurmctld and slurmd with a
# private configuration (no cgroups, no systemd, no DNS), submits
# core/scripts/slurm/paper-array.sbatch for 2 conditions x 2 seeds of a short reduced
# study and merge.sbatch after it, checks that the merged outputs equal one
# single-process `tetherdem paper` run byte for byte, and stops the daemons it
# started (by PID). Prints `slurm: N passed, M failed`.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD

# --- install (only what is missing) ----------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    echo "== installing slurm and munge (Debian packages)"
    # Without a policy-rc.d the packages start system daemons; add one only if
    # there is none, and take away only our own.
    own_policy=0
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
        chmod +x /usr/sbin/policy-rc.d
        own_policy=1
    fi
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurmctld slurmd slurm-client munge
    if (( own_policy )); then rm -f /usr/sbin/policy-rc.d; fi
fi

cargo build --release -q -p tetherdem-cli
bin=$root/target/release/tetherdem

# --- a private cluster ------------------------------------------------------------
w=$(mktemp -d /tmp/tetherdem-slurm.XXXXXX)
chmod 0755 "$w"
mkdir -p "$w"/munge "$w"/state "$w"/spool "$w"/log "$w"/study "$w"/cache
chmod 0755 "$w"/munge
pids=()
stop_daemons() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    for p in "${pids[@]}"; do
        for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$p" 2>/dev/null || true
    done
}
trap stop_daemons EXIT

mungekey --create --keyfile="$w/munge/munge.key" --force
chmod 0400 "$w/munge/munge.key"
sock=$w/munge/munge.socket
munged --foreground --force --key-file="$w/munge/munge.key" --socket="$sock" \
    --pid-file="$w/munge/munged.pid" --log-file="$w/log/munged.log" \
    --seed-file="$w/munge/munged.seed" > "$w/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [[ -S $sock ]] && break; sleep 0.1; done

host=$(hostname -s)
node_line=$(slurmd -C | head -1 | sed -E "s/^NodeName=[^ ]+/NodeName=$host NodeAddr=127.0.0.1/")
: > "$w/plugstack.conf"
port=$(( 20000 + RANDOM % 20000 ))
cat > "$w/slurm.conf" <<EOF
ClusterName=tetherdem
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
SlurmctldPort=$port
SlurmdPort=$(( port + 1 ))
StateSaveLocation=$w/state
SlurmdSpoolDir=$w/spool
SlurmctldPidFile=$w/slurmctld.pid
SlurmdPidFile=$w/slurmd.pid
SlurmctldLogFile=$w/log/slurmctld.log
SlurmdLogFile=$w/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
PlugStackConfig=$w/plugstack.conf
MailProg=/bin/true
ReturnToService=2
SchedulerType=sched/backfill
$node_line State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$w/slurm.conf
echo "== slurm $(slurmd -V) on localhost (config $SLURM_CONF)"
slurmctld -D -i -f "$SLURM_CONF" > "$w/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N "$host" -f "$SLURM_CONF" > "$w/log/slurmd.out" 2>&1 &
pids+=($!)
ready=0
for _ in $(seq 300); do
    if sinfo -h -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; then ready=1; break; fi
    sleep 0.1
done
if (( ! ready )); then
    echo "slurm did not come up; logs:"; tail -n 20 "$w"/log/*
    echo "slurm: 0 passed, 1 failed"; exit 1
fi

# --- the study: array, then merge -------------------------------------------------
passed=0
failed=0
check() { # name, then a command that must succeed
    local name=$1; shift
    if "$@"; then echo "ok: $name"; passed=$((passed + 1)); else echo "FAILED: $name"; failed=$((failed + 1)); fi
}
export TETHERDEM=$bin OUT=$w/study OCS="1 2" SEEDS=2 SCALE=reduced DURATION=0.3 CACHE=$w/cache
cd "$w"
array=$(sbatch --parsable --array=0-3 "$root/core/scripts/slurm/paper-array.sbatch")
merge=$(sbatch --parsable --dependency="afterany:$array" "$root/core/scripts/slurm/merge.sbatch")
echo "submitted array $array and merge $merge"
t0=$SECONDS
while [[ -n $(squeue -h -j "$array,$merge" 2>/dev/null) ]]; do
    if (( SECONDS - t0 > 240 )); then
        echo "timed out after 240 s:"; squeue; scancel "$array" "$merge" || true; break
    fi
    sleep 0.5
done
echo "array and merge finished in $(( SECONDS - t0 )) s"
state() { scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z]*' | sort -u | tr '\n' ' '; }
cat "$w"/tetherdem-*.log 2>/dev/null | grep -E '^array task|done|error' || true

done_count=$(grep -l '"status": "done"' "$w"/study/runs/*/manifest.json 2>/dev/null | wc -l)
check "4 array tasks each ran its shard to the end (found $done_count done)" test "$done_count" -eq 4
check "the merge wrote comparison.md" test -s "$w/study/comparison.md"

"$bin" paper --oc 1,2 --seeds 2 --duration 0.3 --out "$w/ref" --cache "$w/cache" > "$w/ref.log" 2>&1
same=1
for f in comparison.json comparison.md oc1.csv oc2.csv seed1/oc1.csv seed1/oc2.csv seed2/oc1.csv seed2/oc2.csv \
    plots/comparison1_top_view.svg plots/comparison1_displacement.svg \
    plots/comparison1_difference.svg plots/comparison1_connection_force.svg; do
    if ! cmp -s "$w/ref/$f" "$w/study/$f"; then echo "differs: $f"; same=0; fi
done
check "merged outputs equal one single-process paper run byte for byte" test "$same" -eq 1

# --- Slurm's signal reaches the run; the task resumes when submitted again -------
export OUT=$w/long OCS="2" SEEDS=1 DURATION=3
long=$(sbatch --parsable --array=0 "$root/core/scripts/slurm/paper-array.sbatch")
m=$w/long/runs/oc2-seed1/manifest.json
t0=$SECONDS
until grep -qs '"status": "running"' "$m" || (( SECONDS - t0 > 120 )); do sleep 0.2; done
sleep 0.5
scancel --signal=TERM "$long"
t0=$SECONDS
while [[ -n $(squeue -h -j "$long" 2>/dev/null) ]] && (( SECONDS - t0 < 120 )); do sleep 0.2; done
check "scancel --signal=TERM stops the run with a checkpoint (manifest interrupted)" \
    grep -qs '"status": "interrupted"' "$m"
again=$(sbatch --parsable --array=0 "$root/core/scripts/slurm/paper-array.sbatch")
t0=$SECONDS
while [[ -n $(squeue -h -j "$again" 2>/dev/null) ]] && (( SECONDS - t0 < 120 )); do sleep 0.2; done
grep -h "resuming" "$w"/tetherdem-"$again"_0.log || true
"$bin" paper --oc 2 --seed 1 --duration 3 --out "$w/long_ref" --cache "$w/cache" > /dev/null 2>&1
check "the resubmitted task resumes it to the same bytes as an uninterrupted run" \
    cmp -s "$w/long/runs/oc2-seed1/oc2.csv" "$w/long_ref/oc2.csv"
cd "$root"

# --- stop what we started ------------------------------------------------------------
# Job-step processes outlive a job briefly: wait for slurmd's step sockets to go.
for _ in $(seq 100); do
    compgen -G "$w/spool/*.sock" > /dev/null 2>&1 || break
    sleep 0.1
done
stop_daemons
trap - EXIT
left=0
for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && left=1; done
check "the daemons it started are stopped" test "$left" -eq 0
if (( failed == 0 )); then rm -rf "$w"; else echo "kept $w for inspection"; fi
echo "slurm: $passed passed, $failed failed"
(( failed == 0 ))
