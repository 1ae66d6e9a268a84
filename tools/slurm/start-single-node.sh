#!/usr/bin/env bash
# A single-node Slurm on this machine, for the Slurm test (crates/jump-cli/tests/cli_slurm.rs):
# installs Debian's packages if they are missing, then starts munged, slurmctld and slurmd by
# hand (there is no systemd), with their state, logs and pid files under $JUMP_SLURM_DIR
# (default /tmp/jump-slurm). Stop them with tools/slurm/stop-single-node.sh. Needs root.
#
# The configuration goes to /etc/slurm/slurm.conf, where every Slurm command finds it; a
# slurm.conf that this script did not write is never replaced.
set -euo pipefail

dir=${JUMP_SLURM_DIR:-/tmp/jump-slurm}
conf=/etc/slurm/slurm.conf
marker="# written by jump's tools/slurm/start-single-node.sh"

if [ "$(id -u)" -ne 0 ]; then
    echo "start-single-node.sh: needs root (it installs packages and starts daemons)" >&2
    exit 1
fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    echo "installing slurmctld slurmd munge slurm-client" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurmctld slurmd munge slurm-client >/dev/null
fi

if [ -e "$conf" ] && ! grep -qxF "$marker" "$conf"; then
    echo "start-single-node.sh: $conf exists and was not written by this script; not replacing it" >&2
    exit 1
fi

# munge: a key (owner munge, mode 400) and the daemon.
install -d -o munge -g munge -m 700 /etc/munge /var/lib/munge /var/log/munge
install -d -o munge -g munge -m 755 /run/munge
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.1
    done
fi
munge -n | unmunge >/dev/null

# slurm.conf: this node as it is (slurmd -C), one default partition, no accounting.
mkdir -p "$dir/state" "$dir/spool" "$dir/log"
node=$(slurmd -C | head -n 1)
host=$(hostname -s)
cat >"$conf" <<CONF
$marker
ClusterName=jump-ci
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
KillWait=5
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
$node State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

# The daemons, unless they already run (pid file of a live process).
running() { [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }
running "$dir/slurmctld.pid" || slurmctld
running "$dir/slurmd.pid" || slurmd

# Wait until the node takes jobs.
for _ in $(seq 100); do
    state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
    case "$state" in
        idle*|mix*|alloc*) break ;;
        down*|drain*) scontrol update nodename="$host" state=resume 2>/dev/null || true ;;
    esac
    sleep 0.2
done
state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
case "$state" in
    idle*|mix*|alloc*) echo "single-node Slurm up: node $host $state, logs in $dir/log" >&2 ;;
    *)
        echo "start-single-node.sh: node $host is '$state', not idle; see $dir/log" >&2
        exit 1
        ;;
esac
