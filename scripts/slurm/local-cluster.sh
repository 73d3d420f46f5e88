#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, started by hand (no systemd, no cgroups), for CI
# and for trying the sbatch scripts. Debian/Ubuntu, as root.
#
#   scripts/slurm/local-cluster.sh start    # install if needed, start munged, slurmctld, slurmd
#   scripts/slurm/local-cluster.sh status   # sinfo and squeue
#   scripts/slurm/local-cluster.sh stop     # stop the daemons it started
#   scripts/slurm/local-cluster.sh env      # print the export line again
#
# Every command is idempotent. The configuration, state, spool, logs and pid files live in
# ${GEARBIF_SLURM_DIR:-/tmp/gearbif-slurm}. Clients find the cluster through SLURM_CONF, so after
# `start` run the line it prints last:
#
#   eval "$(scripts/slurm/local-cluster.sh start | tail -n 1)"   # or: export SLURM_CONF=...
#
# Environment: GEARBIF_SLURM_DIR (state directory), GEARBIF_SLURM_CPUS (CPUs of the node,
# default nproc), GEARBIF_SLURM_TIMEOUT (seconds to wait for the node, default 60).
# See docs/cluster.md.
set -euo pipefail

STATE_DIR=${GEARBIF_SLURM_DIR:-/tmp/gearbif-slurm}
CONF=$STATE_DIR/slurm.conf
TIMEOUT=${GEARBIF_SLURM_TIMEOUT:-60}
NODE=localhost
MUNGE_KEY=/etc/munge/munge.key
MUNGE_SOCKET_DIR=/run/munge
MUNGE_PID=$MUNGE_SOCKET_DIR/munged.pid

log() { printf 'local-cluster: %s\n' "$*" >&2; }
die() {
    printf 'local-cluster: error: %s\n' "$*" >&2
    exit 1
}

usage() {
    sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
}

need_root() {
    [[ $(id -u) -eq 0 ]] || die "must run as root (it installs packages and starts munged and the Slurm daemons)"
}

install_packages() {
    local missing=()
    command -v slurmctld >/dev/null 2>&1 || missing+=(slurmctld)
    command -v slurmd >/dev/null 2>&1 || missing+=(slurmd)
    command -v sbatch >/dev/null 2>&1 || missing+=(slurm-client)
    command -v munged >/dev/null 2>&1 || [[ -x /usr/sbin/munged ]] || missing+=(munge)
    ((${#missing[@]} == 0)) && return 0
    command -v apt-get >/dev/null 2>&1 || die "missing ${missing[*]} and no apt-get to install them"
    log "installing ${missing[*]} (apt-get)"
    local t0=$SECONDS
    # The packages' maintainer scripts would try to start the services; there is no init here,
    # and we start the daemons ourselves, so forbid it for the duration of the install.
    local policy=/usr/sbin/policy-rc.d had_policy=0
    [[ -e $policy ]] && had_policy=1
    if ((had_policy == 0)); then
        printf '#!/bin/sh\nexit 101\n' >"$policy"
        chmod 755 "$policy"
    fi
    local rc=0
    {
        apt-get update -qq &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
                slurmctld slurmd slurm-client munge
    } >"$STATE_DIR/apt.log" 2>&1 || rc=$?
    ((had_policy == 0)) && rm -f "$policy"
    if ((rc != 0)); then
        tail -n 20 "$STATE_DIR/apt.log" >&2
        die "apt-get failed (exit $rc); the whole log is $STATE_DIR/apt.log"
    fi
    log "installed in $((SECONDS - t0)) s: $(slurmctld -V)"
}

munge_works() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munge() {
    if munge_works; then
        log "munged already running"
        return 0
    fi
    if [[ ! -s $MUNGE_KEY ]]; then
        log "creating $MUNGE_KEY"
        mkdir -p "$(dirname "$MUNGE_KEY")"
        if command -v mungekey >/dev/null 2>&1; then
            mungekey --create --keyfile="$MUNGE_KEY" --force
        else
            dd if=/dev/urandom bs=1 count=1024 of="$MUNGE_KEY" status=none
        fi
    fi
    chown munge:munge "$MUNGE_KEY" "$(dirname "$MUNGE_KEY")"
    chmod 0400 "$MUNGE_KEY"
    chmod 0700 "$(dirname "$MUNGE_KEY")"
    mkdir -p "$MUNGE_SOCKET_DIR" /var/lib/munge /var/log/munge
    chown munge:munge "$MUNGE_SOCKET_DIR" /var/lib/munge /var/log/munge
    chmod 0755 "$MUNGE_SOCKET_DIR"
    # A stale pid file or socket from a killed munged makes the new one refuse to start.
    if [[ -f $MUNGE_PID ]] && ! kill -0 "$(cat "$MUNGE_PID")" 2>/dev/null; then
        rm -f "$MUNGE_PID" "$MUNGE_SOCKET_DIR"/munge.socket.2*
    fi
    log "starting munged"
    runuser -u munge -- /usr/sbin/munged --force ||
        die "munged did not start; see /var/log/munge/munged.log"
    local i
    for ((i = 0; i < 50; i++)); do
        munge_works && break
        sleep 0.1
    done
    munge_works || die "munged is running but 'munge -n | unmunge' fails; see /var/log/munge/munged.log"
    # Remember that this script started it, so that `stop` stops only what `start` started.
    cp "$MUNGE_PID" "$STATE_DIR/munged.pid"
}

write_conf() {
    local cpus=${GEARBIF_SLURM_CPUS:-$(nproc)} mem
    # The memory slurmd sees, so that jobs asking for --mem fit (it is not a consumable here).
    mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
    mkdir -p "$STATE_DIR"/{state,spool,log,run}
    cat >"$CONF.new" <<EOF
# Written by scripts/slurm/local-cluster.sh: a one-node cluster for CI and tests. Not for production.
ClusterName=gearbif
SlurmctldHost=$NODE
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MailProg=/bin/true
# No cgroups, no systemd: plain /proc process tracking, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
# Schedule at once; one CPU is one slot, so 1-CPU array tasks run side by side.
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0,kill_invalid_depend
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
# A node that comes back (a restarted slurmd) is usable again; trust the configured CPUs.
ReturnToService=2
SlurmdParameters=config_overrides
# Finished jobs stay visible to scontrol for 5 minutes (there is no accounting database).
MinJobAge=300
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$STATE_DIR/state
SlurmdSpoolDir=$STATE_DIR/spool
SlurmctldPidFile=$STATE_DIR/run/slurmctld.pid
SlurmdPidFile=$STATE_DIR/run/slurmd.pid
SlurmctldLogFile=$STATE_DIR/log/slurmctld.log
SlurmdLogFile=$STATE_DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$cpus${mem:+ RealMemory=$mem} State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
    mv "$CONF.new" "$CONF"
    # No cgroup.conf: with proctrack/linuxproc and task/none, Slurm 22.05 does not read one.
    rm -f "$STATE_DIR/cgroup.conf"
}

# pid_alive NAME: the daemon whose pid file is $STATE_DIR/run/NAME.pid is running.
pid_alive() {
    local f=$STATE_DIR/run/$1.pid
    [[ -s $f ]] && kill -0 "$(cat "$f")" 2>/dev/null
}

start_daemon() {
    local name=$1
    shift
    if pid_alive "$name"; then
        log "$name already running (pid $(cat "$STATE_DIR/run/$name.pid"))"
        return 0
    fi
    log "starting $name"
    "$@" || die "$name did not start; see $STATE_DIR/log/$name.log"
}

node_state() { sinfo -h -N -n "$NODE" -o '%T' 2>/dev/null | head -n 1; }

wait_ready() {
    local deadline=$((SECONDS + TIMEOUT)) state="" resumed=0
    until scontrol ping 2>/dev/null | grep -q 'is UP'; do
        ((SECONDS < deadline)) || die "slurmctld does not answer after ${TIMEOUT} s; see $STATE_DIR/log/slurmctld.log"
        pid_alive slurmctld || die "slurmctld exited; see $STATE_DIR/log/slurmctld.log"
        sleep 0.5
    done
    while :; do
        state=$(node_state)
        case $state in
            idle* | mixed* | allocated* | completing*) break ;;
            down* | drain* | fail*)
                if ((resumed == 0)); then
                    log "node $NODE is $state; resuming it"
                    scontrol update nodename="$NODE" state=resume || true
                    resumed=1
                fi
                ;;
        esac
        ((SECONDS < deadline)) || die "node $NODE is '${state:-unknown}' after ${TIMEOUT} s; see $STATE_DIR/log/slurmd.log and 'scontrol show node $NODE'"
        pid_alive slurmd || die "slurmd exited; see $STATE_DIR/log/slurmd.log"
        sleep 0.5
    done
}

cmd_start() {
    need_root
    local t0=$SECONDS
    mkdir -p "$STATE_DIR"
    install_packages
    start_munge
    export SLURM_CONF=$CONF
    if ! pid_alive slurmctld; then
        # A fresh controller: no jobs or node state left from an earlier run.
        rm -rf "$STATE_DIR/state" "$STATE_DIR/spool"
        write_conf
    elif ! pid_alive slurmd; then
        write_conf
    fi
    start_daemon slurmctld slurmctld -f "$CONF"
    start_daemon slurmd slurmd -f "$CONF" -N "$NODE"
    wait_ready
    log "ready in $((SECONDS - t0)) s: node $NODE $(node_state), $(sinfo -h -N -n "$NODE" -o '%c') CPUs, partition debug"
    cmd_env
}

cmd_env() { printf 'export SLURM_CONF=%q\n' "$CONF"; }

# stop_pid NAME PIDFILE: SIGTERM, wait up to 20 s, then SIGKILL.
stop_pid() {
    local name=$1 file=$2 pid i
    [[ -s $file ]] || return 0
    pid=$(cat "$file")
    if kill -0 "$pid" 2>/dev/null; then
        log "stopping $name (pid $pid)"
        kill -TERM "$pid" 2>/dev/null || true
        for ((i = 0; i < 200; i++)); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        if kill -0 "$pid" 2>/dev/null; then
            log "$name ignores SIGTERM; killing it"
            kill -KILL "$pid" 2>/dev/null || true
        fi
    fi
    rm -f "$file"
}

# Cancels every job and waits (up to 30 s) for the queue to empty: slurmstepd and the jobs'
# processes outlive slurmd, so stopping the daemons alone would leave them running.
cancel_jobs() {
    pid_alive slurmctld || return 0
    export SLURM_CONF=$CONF
    local jobs i
    jobs=$(squeue -h -o '%A' 2>/dev/null | sort -u | tr '\n' ' ') || return 0
    [[ -n ${jobs// /} ]] || return 0
    log "cancelling jobs $jobs"
    # shellcheck disable=SC2086 # one job id per word
    scancel $jobs 2>/dev/null || true
    for ((i = 0; i < 300; i++)); do
        [[ -z $(squeue -h -o '%A' 2>/dev/null) ]] && return 0
        sleep 0.1
    done
    log "warning: jobs still in the queue after 30 s: $(squeue -h -o '%A %T' | tr '\n' ' ')"
}

cmd_stop() {
    cancel_jobs
    stop_pid slurmd "$STATE_DIR/run/slurmd.pid"
    stop_pid slurmctld "$STATE_DIR/run/slurmctld.pid"
    # Only a munged that `start` started; one that was running before is left alone.
    stop_pid munged "$STATE_DIR/munged.pid"
    local left
    left=$(ps -eo pid=,comm= | awk '$2 == "slurmstepd" {print $1}' | tr '\n' ' ')
    [[ -z $left ]] || log "warning: slurmstepd still running (pids $left): job steps that outlived their slurmd"
    log "stopped"
}

cmd_status() {
    export SLURM_CONF=$CONF
    [[ -f $CONF ]] || die "no $CONF; run '$0 start' first"
    local name
    for name in slurmctld slurmd; do
        if pid_alive "$name"; then
            printf '%s: running (pid %s)\n' "$name" "$(cat "$STATE_DIR/run/$name.pid")"
        else
            printf '%s: not running\n' "$name"
        fi
    done
    if munge_works; then echo "munged: running"; else echo "munged: not running"; fi
    pid_alive slurmctld || return 1
    sinfo
    squeue
}

case ${1:-} in
    start) cmd_start ;;
    stop) cmd_stop ;;
    status) cmd_status ;;
    env) cmd_env ;;
    -h | --help | help) usage ;;
    *) usage ;;
esac
