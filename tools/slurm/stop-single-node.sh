#!/usr/bin/env bash
# Stops the daemons tools/slurm/start-single-node.sh started, by their pid files: slurmd,
# slurmctld, then munged.
set -uo pipefail

dir=${JUMP_SLURM_DIR:-/tmp/jump-slurm}

stop() {
    local name=$1 pidfile=$2
    [ -s "$pidfile" ] || return 0
    local pid
    pid=$(cat "$pidfile")
    if kill -0 "$pid" 2>/dev/null; then
        kill "$pid"
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        if kill -0 "$pid" 2>/dev/null; then
            echo "stop-single-node.sh: $name (pid $pid) did not stop; killing it" >&2
            kill -9 "$pid" 2>/dev/null
        fi
    fi
    rm -f "$pidfile"
}

stop slurmd "$dir/slurmd.pid"
stop slurmctld "$dir/slurmctld.pid"
stop munged /run/munge/munged.pid
