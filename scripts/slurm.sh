# A single-node Slurm cluster on localhost, for the study tests (tests/cli/slurm.rs) and the
# study throughput benchmark (bench/study_throughput.sh). Source it, then `slurm_start` and
# (on exit) `slurm_stop`.
#
# Debian's slurm-wlm and munge, started as plain processes (no systemd): munged, slurmctld and
# slurmd with a generated slurm.conf in a private temporary folder (its own ports, munge
# socket, state and spool folders, no accounting, no cgroups). The tests find it through
# SLURM_CONF. It needs root (to install the packages and run slurmd); without root the Slurm
# test reports that Slurm is unavailable and fails.

SLURM_DIR=""
SLURM_PIDS=()

slurm_install() {
    if command -v sbatch >/dev/null 2>&1 && command -v slurmctld >/dev/null 2>&1 \
        && command -v slurmd >/dev/null 2>&1 && command -v munged >/dev/null 2>&1; then
        return 0
    fi
    echo "installing slurm-wlm and munge (apt-get)" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
}

# A TCP port on 127.0.0.1 that nothing listens on, from a range away from common services.
slurm_free_port() {
    local port
    for _ in $(seq 1 200); do
        port=$((20000 + RANDOM % 20000))
        if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
            echo "$port"
            return 0
        fi
    done
    echo "no free TCP port found for Slurm" >&2
    return 1
}

slurm_write_conf() {
    local cpus mem ctld_port slurmd_port
    cpus=$(nproc)
    # slightly less than the machine has: a node that reports less memory than its
    # configuration says is drained
    mem=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
    ctld_port=$(slurm_free_port)
    slurmd_port=$(slurm_free_port)
    while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(slurm_free_port); done
    cat >"$SLURM_DIR/slurm.conf" <<EOF
ClusterName=locomech
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SLURM_DIR/munge.socket
StateSaveLocation=$SLURM_DIR/state
SlurmdSpoolDir=$SLURM_DIR/spool
SlurmctldPidFile=$SLURM_DIR/slurmctld.pid
SlurmdPidFile=$SLURM_DIR/slurmd.pid
SlurmctldLogFile=$SLURM_DIR/slurmctld.log
SlurmdLogFile=$SLURM_DIR/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=600
KillWait=5
Waittime=0
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
}

slurm_logs() {
    local f
    for f in "$SLURM_DIR"/*.log "$SLURM_DIR"/*.stderr; do
        [ -f "$f" ] || continue
        echo "--- $f (last lines)" >&2
        tail -n 20 "$f" >&2 || true
    done
}

slurm_start() {
    if [ "$(id -u)" != 0 ]; then
        echo "Slurm: not root, so no single-node cluster is started (the Slurm test will fail)" >&2
        return 0
    fi
    slurm_install
    SLURM_DIR=$(mktemp -d /tmp/locomech-slurm.XXXXXX)
    chmod 700 "$SLURM_DIR"
    mkdir -p "$SLURM_DIR/state" "$SLURM_DIR/spool"
    slurm_write_conf
    export SLURM_CONF="$SLURM_DIR/slurm.conf"
    # munge: a fresh key, its own socket
    dd if=/dev/urandom of="$SLURM_DIR/munge.key" bs=1024 count=1 status=none
    chmod 400 "$SLURM_DIR/munge.key"
    munged --foreground --force --socket="$SLURM_DIR/munge.socket" --key-file="$SLURM_DIR/munge.key" \
        --pid-file="$SLURM_DIR/munged.pid" --log-file="$SLURM_DIR/munged.log" \
        --seed-file="$SLURM_DIR/munged.seed" >"$SLURM_DIR/munged.stderr" 2>&1 &
    SLURM_PIDS+=($!)
    for _ in $(seq 1 50); do
        [ -S "$SLURM_DIR/munge.socket" ] && break
        sleep 0.1
    done
    slurmctld -D -c -f "$SLURM_CONF" >"$SLURM_DIR/slurmctld.stderr" 2>&1 &
    SLURM_PIDS+=($!)
    slurmd -D -N localhost -f "$SLURM_CONF" >"$SLURM_DIR/slurmd.stderr" 2>&1 &
    SLURM_PIDS+=($!)
    # ready when the controller answers and the node is idle
    local state=""
    for _ in $(seq 1 60); do
        state=$(sinfo -h -n localhost -o %t 2>/dev/null || true)
        [ "$state" = "idle" ] && break
        sleep 0.5
    done
    if [ "$state" != "idle" ]; then
        echo "Slurm: the single-node cluster did not come up (node state '${state:-no answer}')" >&2
        slurm_logs
        return 0
    fi
    echo "Slurm: single-node cluster up (SLURM_CONF=$SLURM_CONF)" >&2
}

slurm_stop() {
    if [ -n "$SLURM_DIR" ] && [ -n "${SLURM_CONF:-}" ]; then
        scancel --quiet --full --user=root >/dev/null 2>&1 || true
    fi
    local pid
    # slurmd, slurmctld, then munged (the reverse of the start)
    for ((i = ${#SLURM_PIDS[@]} - 1; i >= 0; i--)); do
        pid=${SLURM_PIDS[$i]}
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 1 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
    SLURM_PIDS=()
    if [ -n "$SLURM_DIR" ]; then
        rm -rf "$SLURM_DIR"
        SLURM_DIR=""
    fi
}

