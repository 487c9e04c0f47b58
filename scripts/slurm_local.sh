#!/usr/bin/env bash
# A single-node Slurm on this machine, for trying the job arrays demla writes (--emit-jobs):
# as root, with or without systemd (a container has none). `start` installs slurm-wlm and munge
# when missing (scripts/deps.sh), makes a munge key when there is none, starts munged (unless
# one answers), writes DIR/slurm.conf (this host the controller and the one node, with all its
# cores and memory, one default partition, no accounting; state, spool, pid and log files in
# DIR), starts slurmctld and slurmd and waits until the node is idle. A second `start` finds it
# running and only says so. `stop` ends the daemons it started (their pids are in DIR), munged
# only when it started it. `status` exits 0 when the node answers. On stdout, start prints
#   export SLURM_CONF=DIR/slurm.conf
# which the Slurm commands (sinfo, sbatch, squeue) need: eval "$(scripts/slurm_local.sh start)".
# Usage: scripts/slurm_local.sh [start|stop|status] [DIR]   (DIR: $DEMLA_SLURM_DIR, else /tmp/demla-slurm)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
action=${1:-start}
dir=${2:-${DEMLA_SLURM_DIR:-/tmp/demla-slurm}}
case $action in start | stop | status) ;; *) echo "usage: $0 [start|stop|status] [DIR]" >&2; exit 2 ;; esac
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
export SLURM_CONF=$dir/slurm.conf
say() { echo "slurm_local: $*" >&2; }

# The pid in FILE when that process is alive, else nothing (and exit 1).
live_pid() {
  local pid
  [ -s "$1" ] && pid=$(cat "$1") && [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null && echo "$pid"
}
node_state() { sinfo -h -N -o %T 2>/dev/null | head -n 1; }
# The node idle, or busy with jobs: it answers (a trailing * would say it does not).
node_up() { case $(node_state) in idle | mixed | allocated | completing) return 0 ;; *) return 1 ;; esac; }

stop_pid_file() {
  local pid
  if pid=$(live_pid "$1"); then
    kill "$pid"
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid"
    say "stopped $2 (pid $pid)"
  fi
  rm -f "$1"
}

if [ "$action" = stop ]; then
  stop_pid_file "$dir/slurmd.pid" slurmd
  stop_pid_file "$dir/slurmctld.pid" slurmctld
  [ -e "$dir/munged.ours" ] && stop_pid_file "$dir/munged.pid" munged
  rm -f "$dir/munged.ours"
  exit 0
fi
if [ "$action" = status ]; then
  # The pids first: sinfo without a slurmctld retries for seconds.
  command -v sinfo > /dev/null && [ -f "$SLURM_CONF" ] && live_pid "$dir/slurmctld.pid" > /dev/null &&
    live_pid "$dir/slurmd.pid" > /dev/null && node_up && { say "node $(hostname -s) $(node_state)"; exit 0; }
  say "not running (SLURM_CONF=$SLURM_CONF)"
  exit 1
fi

# ---- start -----------------------------------------------------------------------------
if [ -f "$SLURM_CONF" ] && live_pid "$dir/slurmctld.pid" > /dev/null && live_pid "$dir/slurmd.pid" > /dev/null &&
  node_up; then
  say "already running: node $(hostname -s) $(node_state)"
  echo "export SLURM_CONF=$SLURM_CONF"
  exit 0
fi
[ "$(id -u)" -eq 0 ] || { say "run as root (slurmd starts jobs as their user)"; exit 1; }
bash "$here/deps.sh" slurm-wlm munge >&2

# munge: the key (128 random bytes, the munge user's, mode 0400), its run folders, the daemon.
if [ ! -s /etc/munge/munge.key ]; then
  install -d -o munge -g munge -m 0700 /etc/munge
  rm -f /etc/munge/munge.key
  if command -v mungekey > /dev/null; then
    mungekey --create --keyfile=/etc/munge/munge.key
  else
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=128 status=none
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  say "made a munge key /etc/munge/munge.key"
fi
install -d -o munge -g munge -m 0755 /run/munge
install -d -o munge -g munge -m 0700 /var/log/munge /var/lib/munge
if ! munge -n 2>/dev/null | unmunge > /dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
  for _ in $(seq 50); do munge -n 2>/dev/null | unmunge > /dev/null 2>&1 && break; sleep 0.1; done
  munge -n | unmunge > /dev/null || { say "munged does not answer; see /var/log/munge/munged.log"; exit 1; }
  cp /run/munge/munged.pid "$dir/munged.pid"
  touch "$dir/munged.ours"
  say "started munged (pid $(cat "$dir/munged.pid"))"
fi

# Leftovers of an earlier start that died half-way.
stop_pid_file "$dir/slurmd.pid" slurmd
stop_pid_file "$dir/slurmctld.pid" slurmctld

host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(free -m | awk '/^Mem:/ {print $2}')
mkdir -p "$dir/state" "$dir/spool"
cat > "$SLURM_CONF" <<EOF
# Written by scripts/slurm_local.sh: one node, this host (by its loopback address: no name
# lookup needed), no accounting.
ClusterName=demla
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
# Start pending array tasks at once (within the second), not every 3 s: short tasks (tests of
# a few seconds) would wait longer than they run.
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

failed() {
  say "$1; the logs:"
  tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
  exit 1
}
slurmctld -c || failed "slurmctld did not start"  # -c: a fresh state, no jobs left from an earlier start
slurmd || failed "slurmd did not start"
for _ in $(seq 120); do node_up && break; sleep 0.5; done
node_up || failed "the node is not idle after 60 s (state: $(node_state || true))"
say "running: node $host ($cpus CPUs, $mem_mb MB) $(node_state); logs in $dir"
echo "export SLURM_CONF=$SLURM_CONF"
