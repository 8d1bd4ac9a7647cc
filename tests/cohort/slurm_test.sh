#!/usr/bin/env bash
# A single-node Slurm on this machine (munged with a generated key, slurmctld and slurmd
# on a temporary slurm.conf, loopback only, state in WORKDIR), then the cohort test through
# the profile apps/cohort/slurm: one sbatch job per study.  Every daemon is stopped at the
# end, also on failure.
#   slurm_test.sh TUBETREE WORKDIR
set -euo pipefail
tubetree=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
for p in munged mungekey slurmctld slurmd sbatch scontrol snakemake; do
  command -v $p >/dev/null || PATH=$PATH:/usr/sbin command -v $p >/dev/null || {
    echo "skipped: $p is not installed (bash apps/install-deps.sh)"; exit 77; }
done
export PATH=$PATH:/usr/sbin
if [ "$(id -u)" -ne 0 ]; then echo "skipped: slurmd needs root"; exit 77; fi
rm -rf "$work" && mkdir -p "$work"/{state,spool,log,munge}
cd "$work"
pids=()
stop() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
}
trap stop EXIT
fail() { echo "FAIL: $*" >&2; for f in log/*.log; do echo "== $f"; tail -20 "$f"; done >&2; exit 1; }

# munge: a key of our own, a socket in the work folder
chmod 700 munge
mungekey --create --keyfile="$work/munge/munge.key" 2>/dev/null \
  || dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 600 munge/munge.key
sock=$work/munge/munge.socket
munged --foreground --force --key-file=munge/munge.key --socket="$sock" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/log/munged.log" \
  --seed-file="$work/munge/munge.seed" &
pids+=($!)

read -r ctl_port node_port < <(python3 -c '
import socket
s=[socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
export SLURM_CONF=$work/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=tubetree-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || fail "munged did not start"
slurmctld -D -i -f "$SLURM_CONF" &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" &
pids+=($!)
for _ in $(seq 100); do
  state=$(sinfo -h -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node did not come up (sinfo: '$state')"
# loopback only
if command -v ss >/dev/null; then
  ss -ltnH | awk '{print $4}' | grep -E ":($ctl_port|$node_port)\$" | grep -v '^127\.0\.0\.1:' \
    && { ss -ltnpH; fail "a Slurm daemon listens beyond 127.0.0.1"; }
fi
echo "slurm: node up (ports $ctl_port, $node_port)"

bash "$here/cohort_test.sh" "$tubetree" "$work/cohort" "$src/apps/cohort/slurm" \
  || { cat "$work"/cohort/run1.log >&2 || true; fail "the cohort through Slurm"; }
# the studies ran as Slurm jobs: their batch logs are there
n=$(ls "$work"/cohort/out/.logs/*.log.slurm 2>/dev/null | wc -l)
[ "$n" -eq 4 ] || fail "expected 4 Slurm batch logs, found $n"
# one job per study, with the study's resources: the CT 2 cores, the tree 1
jobs=$(scontrol show job -o)
for id in ct tree broken plain; do
  line=$(grep "JobName=tubetree-study-$id " <<<"$jobs" | tail -1)
  [ -n "$line" ] || fail "no Slurm job for study $id"
  grep -q 'JobState=COMPLETED' <<<"$line" || fail "study $id: $line"
  cpus=$(sed -n 's/.* NumCPUs=\([0-9]*\) .*/\1/p' <<<"$line")
  mem=$(sed -n 's/.* MinMemoryNode=\([0-9.]*[MGT]\) .*/\1/p' <<<"$line" | numfmt --from=iec)
  mem=$(( ${mem:-0} / 1048576 ))
  echo "slurm: study $id: $cpus CPUs, $mem MB"
  [ "${mem:-0}" -ge 1024 ] || fail "study $id asked for ${mem:-?} MB"
  case $id in tree) [ "$cpus" -eq 1 ] ;; *) [ "$cpus" -eq 2 ] ;; esac || fail "study $id: $cpus CPUs"
done
echo "slurm: cohort ran as $n Slurm jobs"
