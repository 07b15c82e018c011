#!/usr/bin/env bash
# A one-node SLURM cluster on this machine for the campaign tests (as root, no systemd):
#   .ci/slurm.sh up DIR    start munged, slurmctld -D and slurmd -D in the background with
#                          DIR/slurm.conf; prints `export SLURM_CONF=DIR/slurm.conf`
#   .ci/slurm.sh down DIR  stop the daemons started by `up DIR` (by their recorded pids)
# Needs Debian's slurm-wlm and munge (.ci/run installs them). Touches nothing outside DIR
# except munged's socket/pid under /run/munge (munged is left alone if it already runs).
set -euo pipefail
cmd="${1:-}"; dir="${2:-}"
[ -n "$cmd" ] && [ -n "$dir" ] || { sed -n 2,7p "$0"; exit 2; }
mkdir -p "$dir"; dir="$(cd "$dir" && pwd)"
case "$cmd" in
up)
  host="$(hostname -s)"
  cpus="$(nproc)"
  mem="$(awk '/MemTotal/ {print int($2/1024) - 512}' /proc/meminfo)"
  mkdir -p "$dir/spool/ctld" "$dir/spool/d" "$dir/log"
  cat > "$dir/slurm.conf" <<CONF
ClusterName=hydropitch-ci
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=6817
SlurmdPort=6818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$dir/spool/ctld
SlurmdSpoolDir=$dir/spool/d
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
InactiveLimit=0
KillWait=10
MinJobAge=30
Waittime=0
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  if ! pgrep -x munged >/dev/null 2>&1; then
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
    if id munge >/dev/null 2>&1; then
      runuser -u munge -- /usr/sbin/munged
    else
      /usr/sbin/munged --force
    fi
    for _ in $(seq 1 20); do [ -s /run/munge/munged.pid ] && break; sleep 0.2; done
    cp /run/munge/munged.pid "$dir/munged.pid"
  fi
  export SLURM_CONF="$dir/slurm.conf"
  /usr/sbin/slurmctld -D -i -f "$SLURM_CONF" > "$dir/log/slurmctld.stdout" 2>&1 &
  echo $! > "$dir/slurmctld.daemon"
  /usr/sbin/slurmd -D -f "$SLURM_CONF" -N "$host" > "$dir/log/slurmd.stdout" 2>&1 &
  echo $! > "$dir/slurmd.daemon"
  for _ in $(seq 1 60); do
    if sinfo -h -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
      echo "export SLURM_CONF=$SLURM_CONF"; exit 0
    fi
    sleep 1
  done
  echo "slurm did not come up; logs in $dir/log" >&2
  tail -5 "$dir/log/"*.log >&2 || true
  exit 1
  ;;
down)
  for f in slurmd.daemon slurmctld.daemon munged.pid; do
    if [ -f "$dir/$f" ]; then
      pid="$(cat "$dir/$f")"
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 1 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
      kill -9 "$pid" 2>/dev/null || true
      rm -f "$dir/$f"
    fi
  done
  ;;
*) sed -n 2,7p "$0"; exit 2 ;;
esac
