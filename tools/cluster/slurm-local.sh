#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, to run tools/cluster/slurm-sweep.sh for real (the
# test tests/cluster/slurm.rs and CI use it). Debian or Ubuntu, as root, without systemd
# (a container or a CI machine): on a machine where systemd runs, use its slurm services.
#
#   tools/cluster/slurm-local.sh start    install (if missing), configure, start, wait for the node
#   tools/cluster/slurm-local.sh stop     cancel every job, then stop every daemon start started
#   tools/cluster/slurm-local.sh status   the daemons this script started, and sinfo
#
# start:
#   - installs Debian's `slurmctld slurmd slurm-client munge` (--no-install-recommends: 8
#     packages; the package scripts create the munge key and start nothing);
#   - writes /etc/slurm/slurm.conf for this host (short hostname, nproc cores, RealMemory from
#     `slurmd -C`; no accounting, no cgroups), marked as this script's: a slurm.conf it did not
#     write is never overwritten. A hostname that does not resolve gets a marked line in
#     /etc/hosts, removed by stop;
#   - starts munged (as munge), slurmctld and slurmd by hand (each daemonises and writes a pid
#     file), recording each one it started; a daemon already running is left alone;
#   - waits until the node is idle.
# stop: cancels every job (job processes outlive slurmd), waits for them to end, then stops
# (SIGTERM, then SIGKILL after 10 s) only the daemons recorded by start, by their pid files.
#
# Environment: STATE_DIR (default /var/lib/uavsim-slurm-local): spool, state and daemon logs;
# MIN_JOB_AGE (default 300, Slurm's own default): slurm.conf's MinJobAge, the seconds Slurm
# keeps a finished job's record (scontrol, squeue) before dropping it. tests/cluster/slurm.rs
# starts the cluster with a few seconds, to check that slurm-sweep.sh --wait reports jobs
# Slurm has already forgotten.
set -euo pipefail

state="${STATE_DIR:-/var/lib/uavsim-slurm-local}"
conf=/etc/slurm/slurm.conf
marker="# Written by uavsim tools/cluster/slurm-local.sh"
hosts_marker="# uavsim slurm-local"
packages=(slurmctld slurmd slurm-client munge)
# The pid file of each daemon (as the package and slurm.conf below put them).
declare -A pidfile=([munged]=/run/munge/munged.pid [slurmctld]=/run/slurmctld.pid
  [slurmd]=/run/slurmd.pid)
wait_s=60
min_job_age="${MIN_JOB_AGE:-300}"

say() { echo "slurm-local: $*" >&2; }
die() {
  say "$*"
  exit 1
}

running() { # NAME: the daemon's pid file names a live process of that name (not a zombie)
  local pid stat
  pid="$(cat "${pidfile[$1]}" 2>/dev/null)" || return 1
  [[ -n "$pid" && "$(cat "/proc/$pid/comm" 2>/dev/null)" == "$1" ]] || return 1
  stat="$(cat "/proc/$pid/stat" 2>/dev/null)" || return 1
  stat="${stat##*) }" # the fields after "(comm) ": the state first
  [[ "${stat:0:1}" != Z ]]
}

install_packages() {
  local missing=0
  for c in slurmctld slurmd sbatch munged; do command -v "$c" >/dev/null || missing=1; done
  [[ -x /usr/sbin/slurmctld && -x /usr/sbin/munged ]] || missing=1
  [[ "$missing" == 1 ]] || return 0
  say "installing ${packages[*]} (Debian packages)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
}

write_config() {
  local host cpus mem
  host="$(hostname -s)"
  if ! getent hosts "$host" >/dev/null; then
    echo "127.0.0.1 $host $hosts_marker" >>/etc/hosts
  fi
  if [[ -e "$conf" ]] && ! head -n 1 "$conf" | grep -qF "$marker"; then
    die "$conf exists and was not written by this script: not touching it"
  fi
  [[ "$min_job_age" =~ ^[0-9]+$ ]] || die "MIN_JOB_AGE must be a whole number of seconds, not '$min_job_age'"
  cpus="$(nproc)"
  mem="$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')"
  [[ -n "$mem" ]] || die "slurmd -C gave no RealMemory"
  install -d "$state/ctld" "$state/d" /etc/slurm
  local old=""
  [[ -e "$conf" ]] && old="$(cat "$conf")"
  cat >"$conf" <<EOF
$marker (start); removed by its stop.
ClusterName=uavsim-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=$min_job_age
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=${pidfile[slurmctld]}
SlurmdPidFile=${pidfile[slurmd]}
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  # A running slurmctld (left alone by start) rereads a changed slurm.conf.
  if [[ -n "$old" && "$old" != "$(cat "$conf")" ]] && running slurmctld; then
    say "slurm.conf changed: scontrol reconfigure"
    scontrol reconfigure
  fi
}

start_daemon() { # NAME COMMAND...: start it unless it runs, and record that this script did
  local name="$1"
  shift
  if running "$name"; then
    say "$name already runs (pid $(cat "${pidfile[$name]}")): left alone"
    return
  fi
  "$@"
  for _ in $(seq 50); do
    running "$name" && break
    sleep 0.1
  done
  running "$name" || die "$name did not start (see $state/*.log)"
  echo "$name" >>"$state/started"
}

wait_for_idle() {
  local host node
  host="$(hostname -s)"
  for _ in $(seq $((wait_s * 2))); do
    node="$(sinfo -h -n "$host" -o %T 2>/dev/null || true)"
    case "$node" in
      idle | mixed | allocated) return 0 ;;
      down* | drain*) scontrol update NodeName="$host" State=RESUME 2>/dev/null || true ;;
    esac
    sleep 0.5
  done
  die "the node did not become idle in ${wait_s} s (state '$node'; see $state/*.log)"
}

start() {
  [[ "$(id -u)" == 0 ]] || die "start needs root (it installs packages and writes /etc/slurm)"
  if [[ -d /run/systemd/system ]]; then
    die "systemd runs here: use the distribution's slurm services instead of this script"
  fi
  install_packages
  write_config
  [[ -s /etc/munge/munge.key ]] || die "no munge key at /etc/munge/munge.key (the munge package makes one)"
  install -d -o munge -g munge -m 0755 /run/munge
  start_daemon munged runuser -u munge -- /usr/sbin/munged
  start_daemon slurmctld /usr/sbin/slurmctld
  start_daemon slurmd /usr/sbin/slurmd
  wait_for_idle
  say "up: $(sinfo -h -o '%P %D node(s) %T %c cores')"
}

stop_daemon() { # NAME: SIGTERM by its pid file, SIGKILL after 10 s
  local name="$1" pid
  running "$name" || return 0
  pid="$(cat "${pidfile[$name]}")"
  kill "$pid"
  for _ in $(seq 100); do
    running "$name" || return 0
    sleep 0.1
  done
  say "$name (pid $pid) did not stop in 10 s: SIGKILL"
  kill -KILL "$pid"
}

stop() {
  [[ "$(id -u)" == 0 ]] || die "stop needs root"
  if running slurmctld; then
    # Cancel every job first: a job's processes outlive slurmd.
    local jobs
    mapfile -t jobs < <(squeue -h -o %A 2>/dev/null)
    if [[ ${#jobs[@]} -gt 0 ]]; then scancel --quiet "${jobs[@]}" || true; fi
    for _ in $(seq $((wait_s * 2))); do
      [[ -z "$(squeue -h -o %A 2>/dev/null)" ]] && break
      sleep 0.5
    done
  fi
  if [[ -f "$state/started" ]]; then
    # The reverse order of start: slurmd, slurmctld, munged.
    for name in slurmd slurmctld munged; do
      grep -qx "$name" "$state/started" && stop_daemon "$name"
    done
    rm -f "$state/started"
  fi
  if [[ -f "$conf" ]] && head -n 1 "$conf" | grep -qF "$marker"; then
    rm -f "$conf"
  fi
  if grep -qF "$hosts_marker" /etc/hosts; then
    # /etc/hosts may be a bind mount (containers): rewrite it in place, never replace it.
    local kept
    kept="$(grep -vF "$hosts_marker" /etc/hosts)"
    printf '%s\n' "$kept" >/etc/hosts
  fi
  say "stopped"
}

status() {
  for name in munged slurmctld slurmd; do
    if running "$name"; then
      local by="not by this script"
      grep -qx "$name" "$state/started" 2>/dev/null && by="started by this script"
      echo "$name: running, pid $(cat "${pidfile[$name]}") ($by)"
    else
      echo "$name: not running"
    fi
  done
  if running slurmctld; then sinfo; fi
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *)
    echo "usage: $0 start|stop|status" >&2
    exit 2
    ;;
esac
