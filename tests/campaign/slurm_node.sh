#!/usr/bin/env bash
# A private single-node Slurm cluster on this machine, for the campaign tests and for trying
# monte_carlo.sh --backend slurm without a real cluster (docs/campaigns.md). Everything lives in
# STATE_DIR: its own munge key and socket, a generated slurm.conf with this machine as the only
# node (its real short hostname and CPU count), free TCP ports for slurmctld and slurmd, the spool
# and state folders, pid and log files. Nothing in /etc, /run or /var is touched, no systemd.
#
#   tests/campaign/slurm_node.sh start STATE_DIR   start munged, slurmctld, slurmd; wait until the
#                                                  node is idle; print `export SLURM_CONF=...`
#   tests/campaign/slurm_node.sh stop STATE_DIR    cancel the jobs left, stop the three daemons
#                                                  (TERM, then KILL)
#
# Exit codes of start: 0 up; 3 Slurm cannot start here (the reason on stderr, daemons stopped);
# 2 bad usage. Needs root (slurmd runs the jobs as their users) and Debian's slurmctld, slurmd,
# slurm-client and munge.
set -euo pipefail

die_usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -eq 2 ] || die_usage
cmd=$1 dir=$2

pid_of() { [ -s "$dir/$1.pid" ] && cat "$dir/$1.pid" 2>/dev/null || true; }

stop_all() {
  local name p
  # Jobs first: a batch job's slurmstepd outlives slurmd, so cancel what is left and wait for it.
  if [ -f "$dir/slurm.conf" ] && [ -n "$(pid_of slurmctld)" ] && kill -0 "$(pid_of slurmctld)" 2>/dev/null; then
    if [ -n "$(SLURM_CONF=$dir/slurm.conf squeue -h -o %i 2>/dev/null)" ]; then
      SLURM_CONF=$dir/slurm.conf scancel --full --quiet --user "$(id -un)" 2>/dev/null || true
      for _ in $(seq 1 100); do
        [ -z "$(SLURM_CONF=$dir/slurm.conf squeue -h -o %i 2>/dev/null)" ] && break
        sleep 0.1
      done
    fi
  fi
  for name in slurmd slurmctld munged; do
    p=$(pid_of "$name")
    [ -n "$p" ] && kill -TERM "$p" 2>/dev/null || true
  done
  for _ in $(seq 1 50); do
    local alive=0
    for name in slurmd slurmctld munged; do
      p=$(pid_of "$name"); [ -n "$p" ] && kill -0 "$p" 2>/dev/null && alive=1
    done
    [ "$alive" -eq 0 ] && break
    sleep 0.1
  done
  for name in slurmd slurmctld munged; do
    p=$(pid_of "$name")
    [ -n "$p" ] && kill -KILL "$p" 2>/dev/null || true
    rm -f "$dir/$name.pid"
  done
  kill_strays
}

# kill_strays: a daemon of this cluster whose pid file was never written or is gone (a try of the
# start loop killed by pid file, a slurmd that forked before writing it) still has this folder on
# its command line (-f STATE_DIR/slurm.conf, --key-file=STATE_DIR/...): stop those too.
kill_strays() {  # kill_strays [NAMES]: NAMES an alternation of daemon names (default all four)
  local stray names=${1:-slurmd|slurmctld|munged|slurmstepd}
  stray=$(pgrep -f -- "^(/usr/sbin/)?($names)( .*)? .*${dir}/" 2>/dev/null || true)
  [ -n "$stray" ] || return 0
  # shellcheck disable=SC2086
  kill -TERM $stray 2>/dev/null || true
  for _ in $(seq 1 20); do
    pgrep -f -- "^(/usr/sbin/)?($names)( .*)? .*${dir}/" >/dev/null 2>&1 || return 0
    sleep 0.1
  done
  # shellcheck disable=SC2086
  kill -KILL $stray 2>/dev/null || true
}

cannot() {  # cannot REASON: Slurm cannot start here
  echo "slurm_node.sh: Slurm cannot start on this machine: $*" >&2
  for f in munged.log slurmctld.log slurmd.log; do
    [ -s "$dir/$f" ] && { echo "--- $dir/$f (last lines)" >&2; tail -n 15 "$dir/$f" >&2; }
  done
  stop_all
  exit 3
}

# A free TCP port below Fast DDS's range (7400 + 250 x domain and up: Berth's runs and tests use
# domains 1..230, which cover 7650..65149, the kernel's ephemeral ports included) and away from a
# system Slurm's defaults (6817, 6818).
free_port() {
  /usr/bin/python3 - "$@" <<'PY'
import os, socket, sys
# Scanned from an offset set by the pid, so clusters started at once (ctest -j) try different ports.
ports = [p for p in range(6200, 7400) if p not in (6817, 6818, 6819) and str(p) not in sys.argv[1:]]
k = (os.getppid() * 37) % len(ports)
for p in ports[k:] + ports[:k]:
    s = socket.socket()
    try:
        s.bind(("0.0.0.0", p))
    except OSError:
        continue
    finally:
        s.close()
    print(p)
    break
else:
    sys.exit("no free port in 6200..7399")
PY
}

case "$cmd" in
  stop) [ -d "$dir" ] && stop_all; exit 0 ;;
  start) ;;
  *) die_usage ;;
esac

[ "$(id -u)" -eq 0 ] || cannot "not root (slurmd must run as root to start jobs)"
for b in munged mungekey slurmctld slurmd sbatch squeue scancel sinfo; do
  command -v "$b" >/dev/null || [ -x "/usr/sbin/$b" ] || cannot "$b not installed (Debian: slurmctld slurmd slurm-client munge)"
done
export PATH=$PATH:/usr/sbin
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
chmod 700 "$dir"
mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
chmod 700 "$dir/munge"

# munge: a key of its own, its socket in STATE_DIR (--force: the folder is private, mode 700,
# where munged wants every user to reach its socket; only root uses this cluster).
[ -s "$dir/munge/munge.key" ] || mungekey --create --keyfile="$dir/munge/munge.key" >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge/munge.key"
munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
  --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munged.seed" ||
  cannot "munged did not start"
for _ in $(seq 1 50); do [ -S "$dir/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$dir/munge/munge.socket" ] || cannot "munged made no socket"

host=$(hostname -s)
cpus=$(nproc)
: >"$dir/plugstack.conf"
write_conf() {  # write_conf CTLD_PORT SLURMD_PORT
cat >"$dir/slurm.conf" <<EOF
# Generated by tests/campaign/slurm_node.sh: a one-node cluster private to $dir
ClusterName=berth-single
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$1
SlurmdPort=$2
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
TmpFS=$dir
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
# Start the next array task as soon as one ends (the default batch_sched_delay waits up to 3 s).
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=300
KillWait=5
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=berth Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}
export SLURM_CONF=$dir/slurm.conf
# Free ports are only free when looked at: a port taken in between (another test's cluster) makes
# a daemon exit, so up to three tries with new ports before giving up.
state="" why=""
for try in 1 2 3; do
  ctld_port=$(free_port) || cannot "no free TCP port"
  slurmd_port=$(free_port "$ctld_port") || cannot "no free TCP port"
  write_conf "$ctld_port" "$slurmd_port"
  why=""
  slurmctld -f "$SLURM_CONF" -i >>"$dir/slurmctld.out" 2>&1 || why="slurmctld did not start"
  [ -n "$why" ] || slurmd -f "$SLURM_CONF" -N "$host" >>"$dir/slurmd.out" 2>&1 || why="slurmd did not start"
  if [ -z "$why" ]; then
    for _ in $(seq 1 200); do
      state=$(sinfo -h -N -n "$host" -o %T 2>/dev/null || true)
      [ "$state" = idle ] && break
      for name in slurmctld slurmd; do
        p=$(pid_of "$name"); { [ -n "$p" ] && kill -0 "$p" 2>/dev/null; } || why="$name exited (see its log)"
      done
      [ -z "$why" ] || break
      sleep 0.1
    done
    [ "$state" = idle ] && break
    why=${why:-"the node did not become idle in 20 s (state '${state:-none}')"}
  fi
  echo "slurm_node.sh: try $try: $why" >&2
  for name in slurmd slurmctld; do p=$(pid_of "$name"); [ -n "$p" ] && kill -KILL "$p" 2>/dev/null; rm -f "$dir/$name.pid"; done
  kill_strays "slurmd|slurmctld|slurmstepd"  # munged stays for the next try
  sleep 0.5
done
[ "$state" = idle ] || cannot "$why"
echo "export SLURM_CONF=$SLURM_CONF"
