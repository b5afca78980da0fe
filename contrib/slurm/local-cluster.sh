#!/usr/bin/env bash
# Brings up a throwaway single-node Slurm cluster from Debian's slurm-wlm and munge
# packages, runs COMMAND in it (SLURM_CONF exported), then stops the daemons.
#
#   contrib/slurm/local-cluster.sh COMMAND [ARGS...]
#
# Everything lives in a temporary folder: munged with its own key and socket
# folder (mode 755), slurmctld -c and slurmd -c on a generated slurm.conf
# (SlurmUser=root: run as root). Ports are picked at random in 20000-59999.
# Every exit path (success, failure, Ctrl-C, timeout) kills the daemons by pid;
# COMMAND is bounded by CLUSTER_TIMEOUT seconds (default 300), start-up by 30 s.
set -euo pipefail
limit=${CLUSTER_TIMEOUT:-300}
dir=$(mktemp -d "${TMPDIR:-/tmp}/ember-slurm.XXXXXX")
pids=()

stop_daemons() {
    local p i
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill "${pids[i]}" 2>/dev/null || true
    done
    for p in "${pids[@]}"; do
        for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$p" 2>/dev/null || true
    done
    if [ -n "${KEEP_CLUSTER_DIR:-}" ]; then echo "cluster folder kept: $dir" >&2; else rm -rf "$dir"; fi
}
trap stop_daemons EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

fail() {
    echo "local-cluster: $*" >&2
    for log in "$dir"/*.log "$dir"/*.out; do [ -f "$log" ] && { echo "--- $log" >&2; tail -n 20 "$log" >&2; }; done
    exit 1
}

# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
    local seconds=$1
    shift
    for _ in $(seq $((seconds * 10))); do "$@" >/dev/null 2>&1 && return 0; sleep 0.1; done
    return 1
}

for tool in munged mungekey slurmctld slurmd sbatch sinfo; do
    command -v "$tool" >/dev/null || PATH=$PATH:/usr/sbin
    command -v "$tool" >/dev/null || fail "$tool not found (apt-get install slurm-wlm munge)"
done

host=$(hostname -s)
mkdir -p "$dir/state" "$dir/spool"
mkdir -m 755 "$dir/munge"
chmod 755 "$dir"
mungekey --create --keyfile="$dir/munge.key" --bits=1024
chmod 600 "$dir/munge.key"
socket=$dir/munge/munge.socket.2
munged --foreground --force --socket="$socket" --key-file="$dir/munge.key" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munged.seed" >"$dir/munged.out" 2>&1 &
pids+=($!)
wait_for 10 test -S "$socket" || fail "munged did not come up"

port=$((20000 + RANDOM % 40000))
cpus=$(nproc)
cat > "$dir/slurm.conf" <<CONF
ClusterName=ember-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MinJobAge=4
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ember Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf
slurmctld -D -c -f "$SLURM_CONF" >"$dir/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -c -f "$SLURM_CONF" -N "$host" >"$dir/slurmd.out" 2>&1 &
pids+=($!)
idle() { sinfo -h -o %T | grep -q '^idle'; }
wait_for 30 idle || fail "the node did not come up idle"
echo "local-cluster: up in $dir (node $host, $cpus CPUs, port $port)" >&2
status=0
timeout "$limit" "$@" || status=$?
[ "$status" -eq 124 ] && echo "local-cluster: command timed out after $limit s" >&2
exit "$status"
