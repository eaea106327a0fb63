#!/usr/bin/env bash
# Throughput of a parameter study: a 10⁴-point beanie study (`beanie sweep` at T = 60, ω from 0.4 to 2, over
# 100 frequencies × 100 amplitudes) run locally with `study run`, then as a Slurm job array of
# shards on a single-node cluster on this machine (scripts/slurm.sh; needs root), and the wall
# time of a 10⁶-point study on 64 nodes extrapolated from the measured per-core rate.
#
#   bench/study_throughput.sh [--points-per-axis N] [--shards S] [--cores-per-node C]
#
# Prints one table. Build first: cargo build --release -p locomech-cli
set -euo pipefail
cd "$(dirname "$0")/.."

AXIS=100
SHARDS=4
CORES_PER_NODE=32
while [ $# -gt 0 ]; do
    case "$1" in
        --points-per-axis) AXIS=$2; shift 2 ;;
        --shards) SHARDS=$2; shift 2 ;;
        --cores-per-node) CORES_PER_NODE=$2; shift 2 ;;
        *) echo "unknown argument $1" >&2; exit 2 ;;
    esac
done
BIN="${CARGO_TARGET_DIR:-$PWD/target}/release/locomech"
[ -x "$BIN" ] || { echo "build first: cargo build --release -p locomech-cli ($BIN is missing)" >&2; exit 1; }
WORK=$(mktemp -d /tmp/locomech-study-bench.XXXXXX)
source scripts/slurm.sh
cleanup() { slurm_stop; rm -rf "$WORK"; }
trap cleanup EXIT

cat >"$WORK/study.toml" <<TOML
command = "beanie sweep"
description = "throughput benchmark"
outputs = ["mean_J_LT"]
[params]
t_end = 60
[[axes]]
name = "frequency"
range = [0.4, 2.0]
count = $AXIS
[[axes]]
name = "amplitude"
range = [0.5, 1.5]
count = $AXIS
TOML
POINTS=$((AXIS * AXIS))
CORES=$(nproc)
now() { date +%s.%N; }

t0=$(now)
"$BIN" --quiet study run "$WORK/study.toml" --out "$WORK/local"
t1=$(now)
LOCAL=$(echo "$t1 - $t0" | bc -l)

SLURM="n/a"
slurm_start
if [ -n "${SLURM_CONF:-}" ] && sinfo -h >/dev/null 2>&1; then
    t0=$(now)
    "$BIN" --quiet study slurm "$WORK/study.toml" --shards "$SHARDS" --cpus 1 --out "$WORK/cluster" --submit
    for _ in $(seq 1 3600); do
        [ -f "$WORK/cluster/results.csv" ] && break
        sleep 0.2
    done
    t1=$(now)
    [ -f "$WORK/cluster/results.csv" ] || { echo "the Slurm run did not finish within 12 minutes" >&2; exit 1; }
    cmp -s "$WORK/local/results.csv" "$WORK/cluster/results.csv" \
        || { echo "the Slurm results differ from the local ones" >&2; exit 1; }
    SLURM=$(echo "$t1 - $t0" | bc -l)
fi

# the per-core rate of the local run, spread over 64 nodes of CORES_PER_NODE cores
RATE=$(echo "$POINTS / $LOCAL / $CORES" | bc -l)
BIG=$(echo "1000000 / ($RATE * 64 * $CORES_PER_NODE)" | bc -l)
printf '%-56s %12s %14s\n' "run ($POINTS points, $CORES cores)" "wall (s)" "points/s"
printf '%-56s %12.2f %14.0f\n' "study run (rayon, all cores)" "$LOCAL" "$(echo "$POINTS / $LOCAL" | bc -l)"
if [ "$SLURM" != "n/a" ]; then
    printf '%-56s %12.2f %14.0f\n' "Slurm job array ($SHARDS shards × 1 cpu) + merge" "$SLURM" "$(echo "$POINTS / $SLURM" | bc -l)"
else
    printf '%-56s %12s %14s\n' "Slurm job array (no cluster: not root?)" "n/a" "n/a"
fi
printf '%-56s %12.1f\n' "10⁶ points on 64 nodes × $CORES_PER_NODE cores (extrapolated)" "$BIG"
