#!/usr/bin/env bash
# Start a single-node Slurm cluster on this machine, for tests and CI.
#
#   bash .ci/slurm/up.sh            # installs Debian's slurm-wlm parts if missing, starts daemons
#   source "${JAMFLOW_SLURM_DIR:-/tmp/jamflow-slurm}/env"   # exports SLURM_CONF for sbatch & co
#   bash .ci/slurm/down.sh          # stops every daemon that up.sh started, by PID
#
# Needs root and no systemd (the Debian packages' services are never started). Everything the
# cluster writes -- slurm.conf, state, spool, logs, PID files -- lives in JAMFLOW_SLURM_DIR, and
# the daemons and clients are pointed at it with -f / SLURM_CONF, so an /etc/slurm/slurm.conf that
# belongs to a real installation is never read or overwritten.
#
# Exit status: 0 when `sinfo` reports the node idle; 2 when the packages cannot be installed (no
# apt, or no registry reachable) -- the tests turn that into a skip; 1 on any other failure, with
# the tail of the daemon logs printed.
set -euo pipefail

STATE="${JAMFLOW_SLURM_DIR:-/tmp/jamflow-slurm}"
WAIT_S="${JAMFLOW_SLURM_WAIT:-60}"
CONF="$STATE/slurm.conf"

log() { echo "slurm-up: $*" >&2; }
alive() { [[ -s "$1" ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

if [[ $(id -u) -ne 0 ]]; then
    log "must run as root (slurmd starts job steps as the submitting user)"
    exit 2
fi

# --- 1. packages ---------------------------------------------------------------------------------
need=()
for pair in slurmctld:slurmctld slurmd:slurmd munged:munge sbatch:slurm-client; do
    command -v "${pair%%:*}" >/dev/null 2>&1 || need+=("${pair#*:}")
done
if ((${#need[@]})); then
    if ! command -v apt-get >/dev/null 2>&1; then
        log "missing ${need[*]} and there is no apt-get to install them"
        exit 2
    fi
    log "installing ${need[*]} from Debian's packages"
    # The packages' postinst would start the services through systemd/sysvinit; there is neither
    # here, and we start the daemons ourselves below, so policy-rc.d's refusal is harmless.
    if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
            --no-install-recommends "${need[@]}"; } >"${TMPDIR:-/tmp}/jamflow-slurm-apt.log" 2>&1
    then
        tail -n 20 "${TMPDIR:-/tmp}/jamflow-slurm-apt.log" >&2
        log "apt-get could not install ${need[*]}"
        exit 2
    fi
fi

mkdir -p "$STATE"/{ctld,spool,log}
cat >"$STATE/env" <<ENV
export SLURM_CONF="$CONF"
ENV
export SLURM_CONF="$CONF"

# Already up (an earlier up.sh whose down.sh did not run)? Then there is nothing to do.
if alive "$STATE/slurmctld.up.pid" && alive "$STATE/slurmd.up.pid" \
        && sinfo -h -o %t 2>/dev/null | grep -qx idle; then
    log "already running (state in $STATE)"
    exit 0
fi

# --- 2. munge --------------------------------------------------------------------------------------
# munged must run as the munge user that owns the key; it wants its socket directory under /run,
# which without systemd's tmpfiles nobody creates.
install -d -o munge -g munge -m 0755 /run/munge
install -d -o munge -g munge -m 0700 /var/log/munge /etc/munge
install -d -o munge -g munge -m 0711 /var/lib/munge
if [[ ! -s /etc/munge/munge.key ]]; then
    log "creating /etc/munge/munge.key"
    dd if=/dev/urandom bs=1 count=1024 status=none >/etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
fi
if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "munged already running; using it (down.sh will leave it alone)"
    rm -f "$STATE/munged.up.pid"
else
    # setpriv execs munged in place, so $! is munged's own PID (runuser would fork).
    setpriv --reuid=munge --regid=munge --init-groups /usr/sbin/munged --foreground </dev/null \
        >"$STATE/log/munged.out" 2>&1 &
    echo $! >"$STATE/munged.up.pid"
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.1
    done
    if ! munge -n | unmunge >/dev/null; then
        tail -n 20 "$STATE/log/munged.out" /var/log/munge/munged.log >&2 || true
        log "munged did not start"
        exit 1
    fi
fi

# --- 3. slurm.conf -----------------------------------------------------------------------------------
# The node is described with the machine's real CPUs and memory as slurmd itself detects them
# (`slurmd -C`); a RealMemory larger than the machine has would drain the node at registration.
node_line=$(slurmd -C | head -n 1)
node_name=$(hostname -s)
hw=$(sed -e 's/^NodeName=[^ ]* //' <<<"$node_line")
cat >"$CONF" <<CONF
# Written by jamflow's .ci/slurm/up.sh: a one-node test cluster. Not for production.
ClusterName=jamflow-test
SlurmctldHost=$node_name(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups without systemd: track processes through /proc, bind no tasks.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
# Allocate single CPUs and memory, so that two 1-CPU jobs share the node.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
DefMemPerCPU=1000
# No accounting storage: sacct has nothing to read (profiles use --slurm-status-command squeue).
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
# ...but keep a plain-text history of every finished job, and keep finished jobs visible to
# scontrol/squeue for 10 minutes, so that tests can check what really ran.
JobCompType=jobcomp/filetxt
JobCompLoc=$STATE/log/jobcomp.log
MinJobAge=600
ReturnToService=2
SlurmdTimeout=30
InactiveLimit=0
KillWait=10
NodeName=$node_name NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=debug Nodes=$node_name Default=YES MaxTime=INFINITE State=UP
CONF

# snakemake-executor-plugin-slurm's job step drops every SLURM_* variable (SLURM_CONF too) before
# it calls srun inside the allocation, so srun there reads only the default /etc/slurm/slurm.conf.
# Point that at ours when the machine has none; down.sh removes the link again. A machine with
# its own slurm.conf is a real cluster's: leave it, and say that nested srun will not find ours.
mkdir -p /etc/slurm
if [[ ! -e /etc/slurm/slurm.conf || -L /etc/slurm/slurm.conf ]]; then
    ln -sfn "$CONF" /etc/slurm/slurm.conf
    echo /etc/slurm/slurm.conf >"$STATE/etc-link.up"
else
    log "warning: /etc/slurm/slurm.conf exists and is not ours; srun inside jobs will read it"
fi

# --- 4. daemons --------------------------------------------------------------------------------------
# -D keeps each daemon in the foreground, so that $! is its PID; -i ignores a stale saved state.
slurmctld -D -i -f "$CONF" </dev/null >"$STATE/log/slurmctld.out" 2>&1 &
echo $! >"$STATE/slurmctld.up.pid"
slurmd -D -N "$node_name" -f "$CONF" </dev/null >"$STATE/log/slurmd.out" 2>&1 &
echo $! >"$STATE/slurmd.up.pid"

deadline=$((SECONDS + WAIT_S))
state=""
while ((SECONDS < deadline)); do
    state=$(sinfo -h -N -o %t 2>/dev/null | head -n 1 || true)
    [[ "$state" == idle ]] && break
    if ! alive "$STATE/slurmctld.up.pid" || ! alive "$STATE/slurmd.up.pid"; then
        break
    fi
    sleep 1
done
if [[ "$state" != idle ]]; then
    log "node not idle after ${WAIT_S}s (state '${state:-none}'); daemon logs:"
    tail -n 15 "$STATE"/log/slurmctld.log "$STATE"/log/slurmd.log \
        "$STATE"/log/slurmctld.out "$STATE"/log/slurmd.out >&2 2>/dev/null || true
    exit 1
fi
log "node $node_name idle ($hw); SLURM_CONF=$CONF"
