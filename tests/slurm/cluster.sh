#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, from Debian's slurm-wlm and munge, for the tests:
#   cluster.sh start DIR   generates DIR/slurm.conf, starts munged, slurmctld and slurmd (as root) bound
#                          to 127.0.0.1 on unusual ports, and waits until the node is idle; prints the
#                          daemons' own log lines and exits 1 if one of them does not come up
#   cluster.sh stop DIR    stops the three daemons by the PIDs in their PID files (never by name)
# Clients talk to it with SLURM_CONF=DIR/slurm.conf. No systemd, cgroups or accounting are needed.
set -uo pipefail
cmd=${1:?start|stop}
dir=$(realpath -m "${2:?DIR}")
conf=$dir/slurm.conf

show_logs() {
  for f in "$dir"/munge/munged.log "$dir"/slurmctld.log "$dir"/slurmd.log; do
    [ -f "$f" ] && { echo "---- $f (last lines)"; tail -n 25 "$f"; }
  done
}

stop() {
  for pidfile in "$dir"/slurmd.pid "$dir"/slurmctld.pid "$dir"/munge/munged.pid; do
    [ -f "$pidfile" ] || continue
    pid=$(cat "$pidfile" 2>/dev/null)
    [ -n "$pid" ] || continue
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
}

if [ "$cmd" = stop ]; then
  stop
  exit 0
fi
[ "$cmd" = start ] || { echo "cluster.sh: start or stop, not $cmd" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "cluster.sh: slurmd must start as root (it runs jobs as their users)" >&2; exit 1; }
for exe in munged slurmctld slurmd sbatch; do
  command -v "$exe" >/dev/null 2>&1 || [ -x "/usr/sbin/$exe" ] || {
    echo "cluster.sh: $exe not found; install Debian's slurm-wlm and munge (scripts/install-deps does)" >&2; exit 1; }
done
mkdir -p "$dir"/state "$dir"/spool "$dir"/munge
chmod 755 "$dir"

# munge: its own key, socket and PID file in DIR, run as the munge user (munged refuses root)
key=$dir/munge/munge.key
[ -f "$key" ] || dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
chown -R munge:munge "$dir"/munge
chmod 700 "$dir"/munge
chmod 400 "$key"
socket=$dir/munge/munge.socket
runuser -u munge -- /usr/sbin/munged --key-file="$key" --socket="$socket" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" --force >/dev/null 2>&1
for _ in $(seq 1 50); do [ -S "$socket" ] && break; sleep 0.1; done
if ! [ -S "$socket" ]; then echo "cluster.sh: munged did not start (it runs as user munge: every folder above $dir/munge must be searchable by it)" >&2; show_logs >&2; stop; exit 1; fi

# ports from the PID, so that two runs on one machine do not meet
base=$((20000 + ($$ % 20000)))
cpus=$(nproc)
cat > "$conf" <<CONF
ClusterName=aplnavtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$base
SlurmdPort=$((base + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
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
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF

/usr/sbin/slurmctld -f "$conf" >>"$dir/slurmctld.log" 2>&1
/usr/sbin/slurmd -f "$conf" >>"$dir/slurmd.log" 2>&1
export SLURM_CONF=$conf
for _ in $(seq 1 100); do
  state=$(sinfo -h -N -o '%T' 2>/dev/null | head -n 1)
  [ "$state" = idle ] && break
  sleep 0.2
done
if [ "${state:-}" != idle ]; then
  echo "cluster.sh: the node did not become idle (sinfo: ${state:-no answer})" >&2
  show_logs >&2
  stop
  exit 1
fi
echo "cluster.sh: slurm up, SLURM_CONF=$conf"
