# shellcheck shell=bash
# A one-node Slurm cluster in a temporary folder, for the farm test (sourced): munged with its own
# key and socket, slurmctld and slurmd with a generated slurm.conf, all as root, on ports that
# were free. slurm_cluster_start DIR starts it and exports SLURM_CONF (or returns 77 with the
# reason on stderr when it cannot start); slurm_cluster_stop stops what it started.
slurm_cluster_pids=()

slurm_cluster_skip() { echo "SKIP: $*" >&2; return 77; }

# A TCP port nothing listens on, from a range the system does not hand out by itself.
slurm_free_port() {
  local p
  for _ in $(seq 50); do
    p=$((20000 + RANDOM % 9000))
    if ! (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null; then echo "$p"; return 0; fi
  done
  return 1
}

slurm_cluster_start() {
  local dir=$1
  [ "$(id -u)" -eq 0 ] || { slurm_cluster_skip "not root: slurmd runs jobs as root here"; return; }
  local tool
  for tool in munged slurmctld slurmd sbatch sinfo scontrol; do
    command -v "$tool" > /dev/null || { slurm_cluster_skip "$tool is not installed (scripts/setup.sh installs slurm-wlm and munge)"; return; }
  done
  mkdir -p "$dir"/{munge,state,spool,log}
  chmod 0700 "$dir/munge"
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 0400 "$dir/munge/munge.key"
  # Every daemon runs in the foreground as a child of the test, so that it goes with it, in a
  # session of its own, so that nothing a daemon signals to its process group reaches the test.
  setsid munged --foreground --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
         --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" \
         > "$dir/log/munged.out" 2>&1 &
  slurm_cluster_pids+=($!)
  local i
  for i in $(seq 50); do [ -S "$dir/munge/munge.socket" ] && break; sleep 0.1; done
  [ -S "$dir/munge/munge.socket" ] \
    || { slurm_cluster_skip "munged did not start: $(tail -2 "$dir/log/munged.log" "$dir/log/munged.out" 2>/dev/null | tr '\n' ' ')"; return; }

  local host ctl_port node_port cpus memory
  host=$(hostname -s)
  ctl_port=$(slurm_free_port) && node_port=$(slurm_free_port) || { slurm_cluster_skip "no free port"; return; }
  cpus=$(nproc)
  memory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
  cat > "$dir/slurm.conf" <<CONF
ClusterName=timelight-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdTimeout=30
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=timelight Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$dir/slurm.conf
  setsid slurmctld -D -f "$SLURM_CONF" > "$dir/log/slurmctld.out" 2>&1 &
  slurm_cluster_pids+=($!)
  setsid slurmd -D -f "$SLURM_CONF" -N "$host" > "$dir/log/slurmd.out" 2>&1 &
  slurm_cluster_pids+=($!)
  for i in $(seq 60); do
    if sinfo -h -N -o '%t' 2> /dev/null | grep -q '^idle'; then return 0; fi
    sleep 0.5
  done
  slurm_cluster_skip "the node did not become idle in 30 s: $(tail -3 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" 2>&1 | tr '\n' ' ')"
}

slurm_cluster_stop() {
  local pid
  for ((i = ${#slurm_cluster_pids[@]} - 1; i >= 0; --i)); do
    pid=${slurm_cluster_pids[i]}
    kill "$pid" 2> /dev/null || true
  done
  for pid in "${slurm_cluster_pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
  done
  slurm_cluster_pids=()
}
