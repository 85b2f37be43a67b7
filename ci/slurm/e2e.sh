#!/usr/bin/env bash
# End-to-end test of `apex slurm` on a real, single-node Slurm cluster
# started here (munged, slurmctld, slurmd on 127.0.0.1; configuration
# ci/slurm/slurm.conf.in, state under a temporary directory):
#
#   1. apex run ci/slurm/e2e.toml locally (13 cases);
#   2. apex slurm ci/slurm/e2e.toml --tasks 4 --submit: a job array of 4
#      shards and the merge job after it;
#   3. waits for the merge (bounded), and checks that the merged summary's
#      names, statuses and lap times equal the local run's, digit for digit.
#
# Stops the daemons it started, by their process ids. Needs root (the
# daemons) and the packages slurm-wlm and munge. APEX: the apex binary
# (default: target/release/apex, built if missing).
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
tasks=${APEX_E2E_TASKS:-4}
timeout_s=${APEX_E2E_TIMEOUT:-300}
apex=${APEX:-$repo/target/release/apex}
if [ ! -x "$apex" ]; then
    cargo build --release -p apex-cli
fi
for tool in munged slurmctld slurmd sbatch scontrol sinfo; do
    command -v "$tool" > /dev/null || { echo "e2e: $tool is not installed (apt-get install slurm-wlm munge)" >&2; exit 2; }
done

state=$(mktemp -d /tmp/apex-slurm-e2e.XXXXXX)
chmod 755 "$state"
pids=()
cleanup() {
    status=$?
    # Stop what we started, newest first, by process id.
    for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
        kill "${pids[i]}" 2> /dev/null || true
    done
    for pid in "${pids[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2> /dev/null || true
    done
    if [ "$status" -ne 0 ]; then
        echo "e2e: failed; logs in $state" >&2
        tail -n 20 "$state"/*.log "$state"/cluster/slurm/*.out 2> /dev/null >&2 || true
    else
        rm -rf "$state"
    fi
    exit "$status"
}
trap cleanup EXIT

host=$(hostname -s)
sed -e "s#@HOST@#$host#g" -e "s#@STATE@#$state#g" -e "s#@USER@#$(id -un)#g" \
    -e "s#@CTLD_PORT@#${APEX_E2E_CTLD_PORT:-16817}#g" -e "s#@SLURMD_PORT@#${APEX_E2E_SLURMD_PORT:-16818}#g" \
    ci/slurm/slurm.conf.in > "$state/slurm.conf"
mkdir -p "$state/ctld" "$state/spool" "$state/munge"
chmod 700 "$state/munge"
export SLURM_CONF=$state/slurm.conf
# The node's short name resolves to the loopback address (no DNS).
if ! getent hosts "$host" > /dev/null; then
    echo "127.0.0.1 $host" >> /etc/hosts
fi

echo "== munged"
dd if=/dev/urandom of="$state/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$state/munge/munge.key"
munged --foreground --force --socket="$state/munge.socket" --key-file="$state/munge/munge.key" \
    --pid-file="$state/munge/munged.pid" --log-file="$state/munged.log" --seed-file="$state/munge/seed" \
    > "$state/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$state/munge.socket" ] && break; sleep 0.1; done

echo "== slurmctld, slurmd"
slurmctld -D -f "$state/slurm.conf" > "$state/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$state/slurm.conf" > "$state/slurmd.out" 2>&1 &
pids+=($!)
deadline=$((SECONDS + 60))
until sinfo -h -o %T 2> /dev/null | grep -q idle; do
    [ $SECONDS -lt $deadline ] || { echo "e2e: the node did not come up" >&2; sinfo >&2 || true; exit 1; }
    sleep 0.5
done
sinfo

echo "== local run"
"$apex" run ci/slurm/e2e.toml --out "$state/local" --quiet

echo "== apex slurm --submit ($tasks tasks)"
"$apex" slurm ci/slurm/e2e.toml --tasks "$tasks" --cpus-per-task 1 --time 00:10:00 \
    --out "$state/cluster" --submit | tee "$state/submit.txt"
array=$(sed -n 's/^array job \([0-9]*\)$/\1/p' "$state/submit.txt")
merge=$(sed -n 's/^merge job \([0-9]*\)$/\1/p' "$state/submit.txt")
[ -n "$array" ] && [ -n "$merge" ] || { echo "e2e: no job ids" >&2; exit 1; }

echo "== waiting for array job $array and merge job $merge (at most ${timeout_s} s)"
deadline=$((SECONDS + timeout_s))
job_state() { scontrol show job "$1" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' '; }
while :; do
    s=$(job_state "$merge")
    case $s in
        *COMPLETED*) break ;;
        *FAILED*|*CANCELLED*|*TIMEOUT*|*NODE_FAIL*|*OUT_OF_MEMORY*|*DEADLINE*)
            echo "e2e: merge job $merge ended $s; array: $(job_state "$array")" >&2; exit 1 ;;
    esac
    [ $SECONDS -lt $deadline ] || { echo "e2e: timed out (merge: $s, array: $(job_state "$array"))" >&2; exit 1; }
    sleep 1
done
echo "array: $(job_state "$array")"

echo "== merged summary against the local run"
cases() { grep -E '^      "(name|status|lap_time_s)": ' "$1/summary.json"; }
n=$(grep -cE '^      "lap_time_s": [0-9]' "$state/local/summary.json")
[ "$n" -ge 12 ] || { echo "e2e: only $n lap times" >&2; exit 1; }
if ! diff <(cases "$state/local") <(cases "$state/cluster"); then
    echo "e2e: the merged summary differs from the local run" >&2
    exit 1
fi
shards=$(ls "$state/cluster/runs" | grep -c '^shard-.*-of-'"$tasks"'.json$')
[ "$shards" -eq "$tasks" ] || { echo "e2e: $shards shard records, expected $tasks" >&2; exit 1; }
echo "e2e ok: $n lap times from $tasks array tasks equal the local run's"
