#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, from Debian 12's packages (slurm-wlm, munge), to
# try povscan's job arrays without a cluster (README, "More than one machine"):
#   scripts/slurm_local.sh start    # installs what is missing, starts munged, slurmctld, slurmd
#   export SLURM_CONF=/tmp/povscan-slurm/slurm.conf   # (start prints it) then sbatch, squeue, ...
#   scripts/slurm_local.sh stop     # cancels every job, stops the daemons
# Needs root (the daemons run as root: SlurmdUser=root). Everything lives in POVSCAN_SLURM_DIR
# (default /tmp/povscan-slurm); slurmctld listens on POVSCAN_SLURM_PORT (default 6817) and slurmd
# on the next port, so that two such clusters can run side by side. No cgroup plugin is used
# (proctrack/linuxproc, task/none), since cgroups fail in containers.
set -euo pipefail
DIR=${POVSCAN_SLURM_DIR:-/tmp/povscan-slurm}
PORT=${POVSCAN_SLURM_PORT:-6817}
CONF=$DIR/slurm.conf
export SLURM_CONF=$CONF

install_missing() {
  local missing=()
  for p in slurm-wlm munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "slurm_local: installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

start_munge() {
  if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  fi
  chown munge:munge /etc/munge/munge.key 2>/dev/null || true
  chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  if ! munge -n >/dev/null 2>&1; then
    if id munge >/dev/null 2>&1; then
      runuser -u munge -- /usr/sbin/munged
    else
      /usr/sbin/munged --force
    fi
  fi
  for _ in $(seq 50); do munge -n >/dev/null 2>&1 && return; sleep 0.1; done
  echo "slurm_local: munged did not start" >&2
  exit 1
}

write_conf() {
  mkdir -p "$DIR/ctld" "$DIR/d" "$DIR/log" "$DIR/run"
  # The node as slurmd sees it (CPUs, sockets, cores, threads, memory), on the loopback address.
  local node
  node=$(slurmd -C | head -1)
  local name=${node#NodeName=}
  name=${name%% *}
  cat >"$CONF" <<EOF
# Written by scripts/slurm_local.sh: a one-node cluster on 127.0.0.1.
ClusterName=povscan
SlurmctldHost=$name(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
StateSaveLocation=$DIR/ctld
SlurmdSpoolDir=$DIR/d
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  echo "$name"
}

case ${1:-start} in
  start)
    install_missing
    start_munge
    name=$(write_conf)
    slurmctld -i -f "$CONF"
    slurmd -f "$CONF" -N "$name"
    for _ in $(seq 100); do
      sinfo -h -o %T 2>/dev/null | grep -q idle && break
      sleep 0.2
    done
    sinfo -h -o %T | grep -q idle || { echo "slurm_local: the node is not idle:"; sinfo; tail "$DIR/log/"*.log; exit 1; } >&2
    echo "slurm_local: one-node cluster up ($name, $(sinfo -h -o %c) CPUs); export SLURM_CONF=$CONF"
    ;;
  stop)
    scancel --quiet --full -u "$(id -un)" 2>/dev/null || true
    for p in slurmd slurmctld; do
      [ -s "$DIR/run/$p.pid" ] && kill "$(cat "$DIR/run/$p.pid")" 2>/dev/null || true
    done
    for _ in $(seq 50); do
      [ -s "$DIR/run/slurmd.pid" ] && kill -0 "$(cat "$DIR/run/slurmd.pid")" 2>/dev/null || break
      sleep 0.1
    done
    echo "slurm_local: stopped (munged keeps running)"
    ;;
  status) sinfo ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
