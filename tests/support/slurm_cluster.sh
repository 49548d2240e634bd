#!/usr/bin/env bash
# slurm_cluster.sh start DIR | stop DIR: a private one-node Slurm cluster (munged, slurmctld,
# slurmd) whose key, socket, config, spool, state, pid and log files all live in DIR, for the
# tests that submit to a real Slurm. Nothing is written under /etc: every command finds the
# cluster through DIR/slurm.conf (SLURM_CONF). `start` returns when the node is idle and writes
# DIR/env (source it); `stop` cancels what still runs and ends each daemon by its pid file.
# slurmd must be root to start job steps: not as root, `start` exits 77 (ctest's skip code).
set -euo pipefail
action=${1:-}
dir=${2:-}
fail() { echo "slurm_cluster: $*" >&2; exit 1; }
case "$action" in
  start | stop) [ -n "$dir" ] || fail "usage: slurm_cluster.sh start|stop DIR" ;;
  *) fail "usage: slurm_cluster.sh start|stop DIR" ;;
esac
conf=$dir/slurm.conf
export SLURM_CONF=$conf
# Marks DIR as this script's, the only kind of folder `stop` removes.
marker=$dir/.slurm_cluster

# Waits up to $1 seconds for the command after it to succeed.
wait_for() {
  local seconds=$1
  shift
  for _ in $(seq $((seconds * 5))); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  return 1
}

# A TCP port nobody listens on, from a range away from the ephemeral ports (32768-60999). Bash's
# /dev/tcp connects only where something listens (no ss or netstat on a minimal VM).
free_port() {
  local port
  for _ in $(seq 100); do
    port=$((20000 + RANDOM % 10000))
    (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null || { echo "$port"; return 0; }
  done
  fail "no free TCP port found in 20000-29999"
}

# Ends the daemons named by their pid files, all at once (each takes about 2 s to exit).
stop_daemons() {
  local pids=() name pid
  for name in "$@"; do
    [ -s "$dir/$name.pid" ] || continue
    pid=$(cat "$dir/$name.pid")
    # A pid file left by a crash may name a process that is not ours by now.
    [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ] || continue
    kill "$pid" 2>/dev/null && pids+=("$pid")
  done
  for pid in "${pids[@]}"; do
    wait_for 15 bash -c "! kill -0 $pid" || kill -9 "$pid" 2>/dev/null || true
  done
}

stop() {
  [ -d "$dir" ] || return 0
  [ -f "$marker" ] || fail "$dir is not a folder this script made: not touching it"
  # Jobs first: a job step (slurmstepd and the task) outlives a killed slurmd.
  if [ -s "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    local jobs
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u || true)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086  # one argument per job id
      scancel $jobs 2>/dev/null || true
      # shellcheck disable=SC2016  # the inner shell expands it
      wait_for 30 bash -c '[ -z "$(squeue -h 2>/dev/null)" ]' ||
        echo "slurm_cluster: jobs still listed 30 s after scancel: $(squeue -h)" >&2
    fi
  fi
  stop_daemons slurmd slurmctld munged
  rm -rf "$dir"
}

# On a failed start: the daemons' own words, then nothing left running.
report_and_stop() {
  local status=$?
  [ "$status" -eq 0 ] && return
  trap - EXIT
  for log in munged.log slurmctld.log slurmd.log; do
    [ -f "$dir/$log" ] && { echo "--- $dir/$log (last lines)" >&2; tail -n 15 "$dir/$log" >&2; }
  done
  stop
  exit "$status"
}

start() {
  [ "$(id -u)" -eq 0 ] || { echo "slurm_cluster: skipped: slurmd must run as root" >&2; exit 77; }
  for tool in munged slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
    command -v "$tool" >/dev/null || fail "$tool is missing (scripts/install-deps.sh installs slurm-wlm and munge)"
  done
  # Left over from an interrupted run: its daemons would hold the old ports and pid files.
  stop
  [ ! -e "$dir" ] || [ -z "$(ls -A "$dir")" ] || fail "$dir exists and is not empty"
  mkdir -p "$dir/state" "$dir/spool"
  : >"$marker"
  # munged refuses a socket in a folder others cannot traverse (mktemp -d makes 0700).
  chmod 0755 "$dir"
  trap report_and_stop EXIT

  local host user node ctld_port slurmd_port
  host=$(hostname -s)
  user=$(id -un)
  # The node line as slurmd itself measures it: a configured CPU count or memory above the real
  # one drains the node.
  node=$(slurmd -C | sed -n 's/^NodeName=[^ ]* //p')
  [ -n "$node" ] || fail "slurmd -C printed no node line"
  ctld_port=$(free_port)
  slurmd_port=$(free_port)
  [ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))
  cat >"$conf" <<EOF
# Written by tests/support/slurm_cluster.sh: a private one-node cluster.
ClusterName=hilstation-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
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
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
# Slurm holds back batch launches up to 3 s by default, to bunch them: each wave of a throttled
# array (--array=...%K) started 3 s after the previous one ended.
SchedulerParameters=batch_sched_delay=0
NodeName=$host NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

  # munged refuses a key that others can read.
  (umask 077 && dd if=/dev/urandom of="$dir/munge.key" bs=1 count=1024 status=none)
  munged --socket="$dir/munge.socket" --key-file="$dir/munge.key" --pid-file="$dir/munged.pid" \
    --log-file="$dir/munged.log" --seed-file="$dir/munged.seed"
  slurmctld -f "$conf"
  wait_for 20 scontrol ping || { echo "slurm_cluster: slurmctld does not answer scontrol ping" >&2; false; }
  # -N: the node is the conf's, whatever the host's name resolves to.
  slurmd -f "$conf" -N "$host"
  # shellcheck disable=SC2016  # the inner shell expands it
  wait_for 30 bash -c '[ "$(sinfo -h -N -o %t)" = idle ]' ||
    { echo "slurm_cluster: the node is not idle after 30 s: $(sinfo -N 2>&1)" >&2; false; }
  trap - EXIT
  echo "export SLURM_CONF=$conf" >"$dir/env"
}

"$action"
