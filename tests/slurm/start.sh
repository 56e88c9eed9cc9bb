#!/usr/bin/env bash
# Starts a single-node Slurm cluster for tests/suite/slurm.rs, everything inside one folder:
#
#   tests/slurm/start.sh DIR CTLD_PORT SLURMD_PORT
#
# - munged, as the `munge` user, on its own socket DIR/munge/munge.socket.2 with the key
#   /etc/munge/munge.key (created with mungekey when missing);
# - DIR/slurm.conf: this host as the one node (CPUs = nproc) and one partition `test`,
#   controller and node on 127.0.0.1 at the given ports, state, spool, pids and logs in DIR;
# - slurmctld and slurmd as root with that configuration.
#
# Each daemon's pid is written to DIR/pids/NAME.pid: tests/slurm/stop.sh DIR stops exactly
# those. Exits non-zero, naming what is missing, where Slurm cannot be had (not root, no
# packages, a daemon that does not come up); the node is idle when it returns 0.
set -euo pipefail
dir=${1:?usage: start.sh DIR CTLD_PORT SLURMD_PORT}
ctld_port=${2:?usage: start.sh DIR CTLD_PORT SLURMD_PORT}
slurmd_port=${3:?usage: start.sh DIR CTLD_PORT SLURMD_PORT}

# The daemons live in /usr/sbin, which a non-login root shell may not have on PATH.
export PATH="$PATH:/usr/sbin:/sbin"
fail() { echo "tests/slurm/start.sh: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || fail "needs root (the daemons run as root and munged as munge)"
for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
    command -v "$tool" >/dev/null 2>&1 || fail "no $tool: apt-get install slurmctld slurmd slurm-client munge (.ci/run does)"
done
id munge >/dev/null 2>&1 || fail "no munge user: apt-get install munge"

mkdir -p "$dir"/{munge,state,spool,logs,pids}
dir=$(cd "$dir" && pwd)
chown munge:munge "$dir/munge"
chmod 0755 "$dir/munge"
if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    mungekey --create --keyfile=/etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
fi

# Waits up to $2 tenths of a second for the command in $1 to succeed.
wait_for() {
    local tries=$2
    until eval "$1" >/dev/null 2>&1; do
        tries=$((tries - 1))
        [ "$tries" -gt 0 ] || return 1
        sleep 0.1
    done
}

socket=$dir/munge/munge.socket.2
runuser -u munge -- munged --socket="$socket" --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed"
wait_for "[ -s '$dir/munge/munged.pid' ] && [ -S '$socket' ]" 100 || fail "munged did not start: $(tail -3 "$dir/munge/munged.log" 2>/dev/null)"
cp "$dir/munge/munged.pid" "$dir/pids/munged.pid"

host=$(hostname -s)
cat > "$dir/slurm.conf" <<CONF
# Written by tests/slurm/start.sh: a one-node test cluster, nothing outside $dir.
ClusterName=skyfleet-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
# Ended jobs stay in squeue for an hour (there is no accounting database for sacct).
MinJobAge=3600
KillWait=5
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/logs/slurmctld.log
SlurmdLogFile=$dir/logs/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf

slurmctld -f "$SLURM_CONF" -i
wait_for "[ -s '$dir/slurmctld.pid' ]" 100 || fail "slurmctld did not start: $(tail -3 "$dir/logs/slurmctld.log" 2>/dev/null)"
cp "$dir/slurmctld.pid" "$dir/pids/slurmctld.pid"
slurmd -f "$SLURM_CONF"
wait_for "[ -s '$dir/slurmd.pid' ]" 100 || fail "slurmd did not start: $(tail -3 "$dir/logs/slurmd.log" 2>/dev/null)"
cp "$dir/slurmd.pid" "$dir/pids/slurmd.pid"
wait_for "sinfo -h -N -o %t | grep -qx idle" 300 || fail "the node did not become idle: $(sinfo -N 2>&1 | tail -2); $(tail -3 "$dir/logs/slurmctld.log")"
echo "slurm up: SLURM_CONF=$SLURM_CONF (controller 127.0.0.1:$ctld_port, node $host with $(nproc) CPUs)"
