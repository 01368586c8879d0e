#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for CI and for trying `rrt-control sweep --slurm`
# on a laptop: installs Debian's (or Ubuntu's) slurm-wlm and munge with apt-get if they are
# missing, writes a minimal slurm.conf (controller and compute node on the loopback
# interface, one partition `local` with every CPU of this machine, no accounting, no
# cgroups), and starts munged, slurmctld and slurmd. Idempotent: run it again to restart.
#
#   .ci/slurm/start-cluster.sh          install if needed, (re)start, wait until the node is idle
#   .ci/slurm/start-cluster.sh --stop   stop the three daemons started by this script
#   .ci/slurm/start-cluster.sh --force  replace a slurm.conf this script did not write
#
# Needs root (or sudo). With systemd as PID 1 the daemons are started as systemd units;
# otherwise (containers, CI sandboxes) they are started directly. The files it writes:
# /etc/slurm/slurm.conf, /etc/slurm/cgroup.conf, /etc/munge/munge.key (if absent), and the
# state, spool and log folders under /var/lib/slurm and /var/log/slurm.
set -euo pipefail

if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "error: run as root (no sudo found)" >&2; exit 1; }
  exec sudo -E bash "$0" "$@"
fi

conf_dir=/etc/slurm
state=/var/lib/slurm
logs=/var/log/slurm
node="$(hostname -s)"
systemd=false
[[ "$(ps -p 1 -o comm= 2>/dev/null)" == systemd ]] && systemd=true

stop() {
  if $systemd; then
    systemctl stop slurmd slurmctld munge 2>/dev/null || true
    return
  fi
  # The daemons this script started, by the process ids in their pid files.
  local pidfile pid
  for pidfile in /run/slurmd.pid /run/slurmctld.pid /run/munge/munged.pid; do
    [[ -s "$pidfile" ]] || continue
    pid="$(cat "$pidfile")"
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    rm -f "$pidfile"
  done
}

marker="# Written by rrt-control's .ci/slurm/start-cluster.sh"
if [[ -s "$conf_dir/slurm.conf" ]] && ! grep -qF "$marker" "$conf_dir/slurm.conf" && [[ "${1:-}" != "--force" ]]; then
  echo "error: $conf_dir/slurm.conf exists and was not written by this script (a real cluster's?);" >&2
  echo "       it is left alone. Run with --force to replace it with the one-node configuration." >&2
  exit 1
fi

if [[ "${1:-}" == "--stop" ]]; then
  stop
  echo "slurm: stopped"
  exit 0
fi

start=$SECONDS
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  echo "== apt-get install slurm-wlm munge"
  command -v apt-get >/dev/null || { echo "error: apt-get not found: install slurm-wlm and munge with your package manager" >&2; exit 1; }
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  # policy-rc.d: keep the packages' own service scripts from starting unconfigured daemons.
  printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
  chmod +x /usr/sbin/policy-rc.d
  trap 'rm -f /usr/sbin/policy-rc.d' EXIT
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
  rm -f /usr/sbin/policy-rc.d
  trap - EXIT
  echo "   (installed in $((SECONDS - start)) s)"
fi
slurm_version="$(slurmctld -V 2>/dev/null | awk '{print $2}')"

stop

# munge: a key shared by every node (here one), readable by munge only.
mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
if [[ ! -s /etc/munge/munge.key ]]; then
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
chmod 0700 /etc/munge /var/lib/munge /var/log/munge
chmod 0755 /run/munge
chmod 0400 /etc/munge/munge.key

slurm_user=root
id slurm >/dev/null 2>&1 && slurm_user=slurm
mkdir -p "$conf_dir" "$state/slurmctld" "$state/slurmd" "$logs"
chown -R "$slurm_user" "$state/slurmctld" "$logs"
cpus="$(nproc)"
# Leave a little memory to the system; slurmd refuses a node claiming more than it has.
mem_mb="$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)"
cat >"$conf_dir/slurm.conf" <<EOF
${marker}: one node on the loopback interface.
ClusterName=rrt-local
SlurmctldHost=${node}(127.0.0.1)
SlurmUser=${slurm_user}
AuthType=auth/munge
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=${state}/slurmctld
SlurmdSpoolDir=${state}/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=${logs}/slurmctld.log
SlurmdLogFile=${logs}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName=${node} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=${mem_mb} State=UNKNOWN
PartitionName=local Nodes=${node} Default=YES MaxTime=INFINITE State=UP
EOF
# No cgroup plugin: containers and CI sandboxes rarely delegate cgroups.
cat >"$conf_dir/cgroup.conf" <<EOF
CgroupPlugin=disabled
EOF
if [[ "$slurm_version" == 22.* ]]; then
  # Slurm 22.05 has no `disabled` cgroup plugin (and no cgroup-based plugin is configured).
  echo "CgroupAutomount=no" >"$conf_dir/cgroup.conf"
fi

echo "== starting munged, slurmctld, slurmd (Slurm ${slurm_version:-?}, node ${node}, ${cpus} CPUs, ${mem_mb} MB)"
if $systemd; then
  systemctl restart munge
  systemctl restart slurmctld
  systemctl restart slurmd
else
  runuser -u munge -- /usr/sbin/munged --force
  slurmctld
  slurmd
fi
munge -n | unmunge >/dev/null || { echo "error: munge does not work (see /var/log/munge)" >&2; exit 1; }

# Wait until the node takes jobs.
for _ in $(seq 120); do
  node_state="$(sinfo -h -n "$node" -o %T 2>/dev/null | head -1 || true)"
  case "$node_state" in
    idle* | mixed* | allocated*) break ;;
    down* | drain*) scontrol update nodename="$node" state=resume >/dev/null 2>&1 || true ;;
  esac
  sleep 0.5
done
if ! sinfo -h -n "$node" -o %T | grep -Eq '^(idle|mixed|allocated)'; then
  echo "error: the node did not become idle: $(sinfo -h -n "$node" -o '%T %E' 2>&1)" >&2
  tail -5 "$logs/slurmctld.log" "$logs/slurmd.log" >&2 || true
  exit 1
fi
sinfo
echo "slurm: up ($((SECONDS - start)) s)"
