#!/usr/bin/env bash
# Stop the test cluster that .ci/slurm/up.sh started: cancel its jobs, then stop slurmd, slurmctld
# and munged -- each by the PID that up.sh recorded, never by name, so that daemons this script
# did not start (a real cluster's, another user's munged) are left alone.
#
#   bash .ci/slurm/down.sh          # JAMFLOW_SLURM_DIR as for up.sh; KEEP=1 keeps the state dir
set -uo pipefail

STATE="${JAMFLOW_SLURM_DIR:-/tmp/jamflow-slurm}"
export SLURM_CONF="$STATE/slurm.conf"
log() { echo "slurm-down: $*" >&2; }

stop_pid_file() { # stop_pid_file FILE NAME: SIGTERM, wait up to 15 s, then SIGKILL
    local file=$1 name=$2 pid
    [[ -s "$file" ]] || return 0
    pid=$(cat "$file")
    if kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid" 2>/dev/null
        for _ in $(seq 150); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        if kill -0 "$pid" 2>/dev/null; then
            log "$name ($pid) ignored SIGTERM; sending SIGKILL"
            kill -KILL "$pid" 2>/dev/null
        fi
        log "stopped $name ($pid)"
    fi
    rm -f "$file"
}

# Jobs still running belong to this private cluster (the tests' own); their slurmstepd processes
# would outlive slurmd, so cancel them while slurmctld can still do it.
if [[ -s "$STATE/slurmctld.up.pid" ]] && kill -0 "$(cat "$STATE/slurmctld.up.pid")" 2>/dev/null
then
    if [[ -n $(squeue -h -o %i 2>/dev/null) ]]; then
        log "cancelling jobs: $(squeue -h -o %i | tr '\n' ' ')"
        scancel --full $(squeue -h -o %i) 2>/dev/null || true
        for _ in $(seq 30); do
            [[ -z $(squeue -h -t R,CG,PD -o %i 2>/dev/null) ]] && break
            sleep 1
        done
    fi
fi

stop_pid_file "$STATE/slurmd.up.pid" slurmd
stop_pid_file "$STATE/slurmctld.up.pid" slurmctld
stop_pid_file "$STATE/munged.up.pid" munged

# Remove the /etc/slurm/slurm.conf link only if up.sh made it and it still points at our conf.
if [[ -s "$STATE/etc-link.up" ]]; then
    link=$(cat "$STATE/etc-link.up")
    [[ -L "$link" && $(readlink "$link") == "$STATE/slurm.conf" ]] && rm -f "$link"
    rm -f "$STATE/etc-link.up"
fi

if [[ "${KEEP:-0}" != 1 ]]; then
    # Keep the logs for a post-mortem; drop state and spool so that the next up.sh starts afresh.
    rm -rf "$STATE/ctld" "$STATE/spool"
fi
