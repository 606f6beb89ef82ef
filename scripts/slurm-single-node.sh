#!/usr/bin/env bash
# A Slurm cluster of one node, this machine, in a folder of its own: for trying a sweep's job
# array (slurm.sbatch) without a cluster, and for the tests (tests/sweep_engines.rs).
#
#   scripts/slurm-single-node.sh start DIR [CTLD_PORT SLURMD_PORT]
#   export SLURM_CONF=DIR/slurm.conf      # then sbatch, squeue, scancel talk to it
#   scripts/slurm-single-node.sh stop DIR
#
# `start` generates a MUNGE key and a slurm.conf in DIR, starts munged, slurmctld and slurmd
# (each with its PID file, log and state in DIR, nothing in /etc or /var), waits until the
# node is idle and prints the SLURM_CONF line; on failure it prints why (the daemons' logs)
# and exits 1. `stop` stops the daemons that `start` started, by their PID files. The
# daemons run as the calling user; with no cgroups, processes are tracked by their parent
# (proctrack/linuxproc) and tasks are not bound (task/none). scripts/install-slurm.sh
# installs Slurm and MUNGE.
set -euo pipefail

usage() {
    echo "usage: $0 start DIR [CTLD_PORT SLURMD_PORT] | stop DIR" >&2
    exit 2
}
[ $# -ge 2 ] || usage
action=$1
dir=$(realpath -m "$2")

stop() {
    local name pidfile pid
    for name in slurmd slurmctld munged; do
        pidfile="$dir/$name.pid"
        [ -f "$pidfile" ] || continue
        pid=$(cat "$pidfile")
        if kill "$pid" 2>/dev/null; then
            for _ in $(seq 100); do
                kill -0 "$pid" 2>/dev/null || break
                sleep 0.1
            done
            kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null
        fi
        rm -f "$pidfile"
    done
}

# the last lines of each daemon's log, for a failure's message
logs() {
    local f
    for f in "$dir"/log/*.log; do
        [ -f "$f" ] || continue
        echo "--- $f" >&2
        tail -n 15 "$f" >&2
    done
}

fail() {
    echo "slurm-single-node: $*" >&2
    logs
    stop
    exit 1
}

case "$action" in
stop)
    stop
    exit 0
    ;;
start) ;;
*) usage ;;
esac

ctld_port=${3:-16817}
slurmd_port=${4:-16818}
for cmd in munged mungekey slurmctld slurmd sbatch sinfo; do
    command -v "$cmd" >/dev/null || fail "$cmd is not installed (scripts/install-slurm.sh installs it)"
done
for port in "$ctld_port" "$slurmd_port"; do
    if (echo >"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
        fail "port $port is in use: give two free ports"
    fi
done

user=$(id -un)
node=$(hostname -s)
cpus=$(nproc)
# half the memory available now, in MiB: a node that reports less than its slurm.conf says
# is drained
memory=$(awk '/MemAvailable/ { print int($2 / 2048) }' /proc/meminfo)
mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
chmod 700 "$dir/munge"

mungekey --create --force --keyfile="$dir/munge/munge.key" ||
    fail "mungekey could not create a key"
munged --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munged.pid" --log-file="$dir/log/munged.log" \
    --seed-file="$dir/munge/munged.seed" ||
    fail "munged did not start"

cat >"$dir/slurm.conf" <<EOF
# A cluster of one node in $dir, written by $0.
ClusterName=single
SlurmctldHost=$node(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=single Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$dir/slurm.conf"

slurmctld || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
for _ in $(seq 300); do
    state=$(sinfo -h -n "$node" -o %t 2>/dev/null || true)
    if [ "$state" = "idle" ]; then
        echo "export SLURM_CONF=$SLURM_CONF"
        exit 0
    fi
    sleep 0.1
done
fail "the node $node is not idle after 30 s (sinfo says: ${state:-nothing})"
