#!/usr/bin/env bash
# A real single-node Slurm on this machine, for testing profiles/slurm (tests/test_slurm.py, CI).
#
#   profiles/slurm/local-cluster.sh start    install slurm-wlm + munge if missing, write the config,
#                                            start munged, slurmctld, slurmd; wait for an idle node
#   profiles/slurm/local-cluster.sh stop     stop the daemons this script started
#   profiles/slurm/local-cluster.sh status   which daemons run, and `sinfo`
#
# Needs root (apt-get, /etc/slurm, /etc/munge) on Debian 12. Daemons are started directly, not
# through systemd (there may be none). `start` is idempotent: what already runs is kept, what is
# missing is started. One node (this machine, its real CPUs and memory from `slurmd -C`), one
# default partition, no accounting database (so `sacct` does not work: the profile asks the
# plugin for `squeue` status checks). State, logs and pid files live under $PERCHPIPE_SLURM_DIR
# (default /var/tmp/perchpipe-slurm); the config is written to /etc/slurm/slurm.conf, where the
# Slurm commands look without SLURM_CONF, and is only ever overwritten if this script wrote it.
set -euo pipefail

STATE_DIR=${PERCHPIPE_SLURM_DIR:-/var/tmp/perchpipe-slurm}
PARTITION=${PERCHPIPE_SLURM_PARTITION:-debug}
CONF_DIR=/etc/slurm
CONF=$CONF_DIR/slurm.conf
MARKER="# written by perchpipe profiles/slurm/local-cluster.sh"
MUNGE_KEY=/etc/munge/munge.key
MUNGE_SOCKET=/run/munge/munge.socket.2
MUNGE_PID=/run/munge/munged.pid
WAIT_S=${PERCHPIPE_SLURM_WAIT_S:-90}

log() { echo "local-cluster: $*" >&2; }
die() { log "error: $*"; exit 1; }

# Is daemon $1 (munged, slurmctld, slurmd) running, as started by this script? Its pid file in
# $STATE_DIR names a live process of that name (not a stale pid reused by something else).
alive() {
    local pidfile=$STATE_DIR/$1.pid
    [[ -s $pidfile ]] && [[ $(cat "/proc/$(cat "$pidfile")/comm" 2>/dev/null) == "$1" ]]
}

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
    local seconds=$1 what=$2; shift 2
    local deadline=$((SECONDS + seconds))
    until "$@" >/dev/null 2>&1; do
        ((SECONDS < deadline)) || return 1
        sleep 0.5
    done
    log "$what"
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; then
        return
    fi
    [[ $EUID -eq 0 ]] || die "slurm-wlm/munge are not installed and installing them needs root"
    local t0=$SECONDS
    log "installing slurm-wlm and munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
    log "installed in $((SECONDS - t0)) s"
}

munge_ok() { munge -n -S "$MUNGE_SOCKET" | unmunge -S "$MUNGE_SOCKET" >/dev/null; }

start_munge() {
    if munge_ok 2>/dev/null; then
        log "munged already running"
        return
    fi
    if [[ ! -s $MUNGE_KEY ]]; then
        log "creating $MUNGE_KEY"
        install -d -o munge -g munge -m 0700 /etc/munge
        dd if=/dev/urandom of="$MUNGE_KEY" bs=1024 count=1 status=none
    fi
    chown munge:munge "$MUNGE_KEY"
    chmod 0400 "$MUNGE_KEY"
    install -d -o munge -g munge -m 0755 /run/munge
    install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
    # as its own user, like the packaged service (munged checks the owner of its key and dirs)
    runuser -u munge -- munged --socket="$MUNGE_SOCKET" --pid-file="$MUNGE_PID"
    wait_for 20 "munged started" munge_ok || die "munged did not come up (see /var/log/munge/munged.log)"
    cp "$MUNGE_PID" "$STATE_DIR/munged.pid"  # ours to stop (one started otherwise is left alone)
}

write_config() {
    if [[ -e $CONF ]] && ! grep -qF "$MARKER" "$CONF"; then
        die "$CONF exists and was not written by this script; not touching it"
    fi
    local host node
    host=$(hostname -s)
    # "NodeName=<host> CPUs=.. Boards=.. SocketsPerBoard=.. CoresPerSocket=.. ThreadsPerCore=..
    #  RealMemory=..": the machine as slurmd sees it, so the node registers as valid
    node=$(slurmd -C 2>/dev/null | grep -m1 '^NodeName=') || die "slurmd -C printed no node line"
    install -d -m 0755 "$CONF_DIR" "$STATE_DIR" "$STATE_DIR/ctld" "$STATE_DIR/d"
    cat >"$CONF.tmp" <<EOF
$MARKER
# A single-node test cluster: this machine is both controller and compute node.
ClusterName=perchpipe
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
# no cgroups needed: plain process tracking, no task binding, no accounting
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
# cores are consumable (jobs share the node); memory is checked against the node, not reserved
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# finished jobs stay visible to squeue this long: the plugin's status checks use squeue (no
# sacct here) and need MinJobAge >= 3 x its first-check delay
MinJobAge=600
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=60
StateSaveLocation=$STATE_DIR/ctld
SlurmdSpoolDir=$STATE_DIR/d
SlurmctldPidFile=$STATE_DIR/slurmctld.pid
SlurmdPidFile=$STATE_DIR/slurmd.pid
SlurmctldLogFile=$STATE_DIR/slurmctld.log
SlurmdLogFile=$STATE_DIR/slurmd.log
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    if [[ -e $CONF ]] && cmp -s "$CONF.tmp" "$CONF"; then
        rm -f "$CONF.tmp"
    else
        mv "$CONF.tmp" "$CONF"
        log "wrote $CONF"
    fi
}

node_ready() {  # the node is up and can take jobs
    local state
    state=$(sinfo -h -N -o '%t' 2>/dev/null | head -1)
    [[ $state == idle || $state == mix || $state == alloc ]]
}

start() {
    install_packages
    mkdir -p "$STATE_DIR"
    start_munge
    write_config
    if alive slurmctld; then
        log "slurmctld already running"
    else
        slurmctld
        wait_for 30 "slurmctld started" scontrol ping || die "slurmctld did not answer (see $STATE_DIR/slurmctld.log)"
    fi
    if alive slurmd; then
        log "slurmd already running"
    else
        slurmd
        wait_for 20 "slurmd started" alive slurmd || die "slurmd did not start (see $STATE_DIR/slurmd.log)"
    fi
    if ! wait_for "$WAIT_S" "node $(hostname -s) is ready" node_ready; then
        # a node left down/drained by an earlier run comes back once asked to
        scontrol update NodeName="$(hostname -s)" State=RESUME 2>/dev/null || true
        wait_for 30 "node $(hostname -s) is ready" node_ready || {
            sinfo -N -l >&2 || true
            die "node not idle after ${WAIT_S}s (see $STATE_DIR/slurmd.log, slurmctld.log)"
        }
    fi
    sinfo >&2
}

stop_one() {  # stop_one NAME: TERM the pid in its pid file, wait, then KILL
    local pidfile=$STATE_DIR/$1.pid pid
    if ! alive "$1"; then
        rm -f "$pidfile"
        return
    fi
    pid=$(cat "$pidfile")
    kill -TERM "$pid"
    for _ in $(seq 40); do
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.25
    done
    if kill -0 "$pid" 2>/dev/null; then
        kill -KILL "$pid"
    fi
    rm -f "$pidfile"
    log "stopped $1 ($pid)"
}

stop() {
    # jobs still running on the node end with slurmd's job steps
    if alive slurmctld; then
        local jobs
        jobs=$(squeue -h -o %A 2>/dev/null || true)
        [[ -z $jobs ]] || scancel --quiet $jobs || true
    fi
    stop_one slurmd
    stop_one slurmctld
    stop_one munged
}

status() {
    local name rc=0
    for name in munged slurmctld slurmd; do
        if alive "$name"; then
            echo "$name: running (pid $(cat "$STATE_DIR/$name.pid"))"
        else
            echo "$name: not running"
            rc=1
        fi
    done
    if ((rc == 0)); then
        sinfo
    fi
    return $rc
}

case ${1:-} in
    start) start ;;
    stop) stop ;;
    status) status ;;
    restart) stop; start ;;
    *) echo "usage: $0 start|stop|status|restart" >&2; exit 2 ;;
esac
