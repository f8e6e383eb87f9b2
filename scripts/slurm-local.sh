#!/usr/bin/env bash
# Sets up a one-node Slurm on this machine (Debian 12's slurm-wlm 22.05 and munge), to try the
# docs/slurm.md's recipe without a cluster. As root, or with sudo. It installs the two packages
# if missing, writes /etc/slurm/slurm.conf for this host's cores and memory, and starts munged,
# slurmctld and slurmd by hand (no systemd needed). Idempotent: run again to restart them.
#   scripts/slurm-local.sh          set up and start, then wait until the node is idle
#   scripts/slurm-local.sh --stop   stop the three daemons
# Measured on a 2-core Debian 12 machine: 45 s with the packages to install, 3 s without.
set -euo pipefail
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

stop() {
  for d in slurmd slurmctld munged; do $sudo pkill -x "$d" 2>/dev/null || true; done
  sleep 1
}
case "${1:-}" in
  "") ;;
  --stop) stop; echo "slurm-local: stopped"; exit 0 ;;
  *) echo "slurm-local: unknown option \"$1\" (only --stop)" >&2; exit 2 ;;
esac

missing=()
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm-local: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

host=$(hostname -s)
cpus=$(nproc)
memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))  # MiB, 1 GiB left over
# One node that is also the controller; processes tracked without cgroups (containers often
# have none writable); cores as consumable resources, so --cpus-per-task packs tasks on it;
# each ended job's start, end and state in /var/log/slurm/jobcomp.log (there is no sacct).
$sudo tee /etc/slurm/slurm.conf >/dev/null <<CONF
ClusterName=duet-local
SlurmctldHost=$host
SlurmUser=slurm
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=/var/log/slurm/jobcomp.log
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

stop
$sudo install -d -o slurm -g slurm /var/spool/slurmctld /var/log/slurm
$sudo install -d /var/spool/slurmd
$sudo install -d -o munge -g munge -m 0755 /run/munge
[ -s /etc/munge/munge.key ] || $sudo /usr/sbin/mungekey --create
$sudo runuser -u munge -- /usr/sbin/munged
$sudo /usr/sbin/slurmctld
$sudo /usr/sbin/slurmd
for _ in $(seq 30); do
  state=$(sinfo --noheader --format=%T 2>/dev/null || true)
  case "$state" in idle*) echo "slurm-local: node $host idle, $cpus CPUs, ${memory} MiB"; exit 0 ;; esac
  sleep 1
done
echo "slurm-local: the node did not come up (sinfo says \"${state:-nothing}\"); see /var/log/slurm/" >&2
exit 1
