#!/usr/bin/env bash
# `refshape sweep --engine slurm` against a real Slurm (scripts/slurm-local.sh start first; .ci/run
# does; SLURM_CONF as that script prints it, unless set): about a minute on 2 cores. Not part of the ctest suite, which needs no Slurm.
#
#   bash scripts/slurm-test.sh [REFSHAPE]      (default: build/release/bin/refshape)
#
#   1. a 12-point sweep with --engine slurm --wait gives the local sweep's summary.csv, byte for byte
#   2. a task cancelled while it runs: the merge names what is missing; the same command again
#      submits exactly those points and completes the sweep
#   3. a failing point is reported (its task FAILED, the merge names it, exit 1); a diverging point
#      is a result (its task COMPLETED, its row "diverged: ...", not resubmitted by a second run)
# Exit 0 if all pass; the work folder is kept when one fails (its path is printed).
set -euo pipefail
cd "$(dirname "$0")/.."
EXE=$(realpath "${1:-build/release/bin/refshape}")
[[ -x $EXE ]] || { echo "slurm-test: $EXE is not an executable" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "slurm-test: no sbatch (bash scripts/slurm-local.sh start)" >&2; exit 2; }
# The Slurm of scripts/slurm-local.sh (its own slurm.conf), unless SLURM_CONF names another.
[[ -n ${SLURM_CONF:-} ]] || eval "$(bash scripts/slurm-local.sh env)"
export SLURM_CONF
WOOD=$(realpath scenarios/wood_contact.yaml)
HUMAN=$(realpath scenarios/human_contact.yaml)
WORK=$(mktemp -d /tmp/refshape-slurm-test.XXXXXX)
FAILED=0
T0=$SECONDS

cleanup() {
  # Jobs of this test that are still queued (a failed check) are cancelled, by their ids.
  local ids
  ids=$(cat "$WORK"/*/slurm/jobs.txt 2>/dev/null | awk '{print $2}' | tr '\n' ' ')
  [[ -n $ids ]] && scancel $ids 2>/dev/null || true
  if ((FAILED == 0)); then rm -rf "$WORK"; else echo "slurm-test: evidence kept in $WORK" >&2; fi
}
trap cleanup EXIT

check() {  # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then
    echo "slurm-test: ok: $what"
  else
    echo "slurm-test: FAIL: $what" >&2
    FAILED=1
  fi
}

# Waits until no job of the folder's last submission is queued or running.
wait_jobs() {
  local ids
  ids=$(awk '{print $2}' "$1/slurm/jobs.txt" | paste -sd,)
  for _ in $(seq 3000); do  # a guard against a hang (600 s), never reached on a loaded host
    [[ -z $(squeue -h -j "$ids" 2>/dev/null) ]] && return 0
    sleep 0.2
  done
  echo "slurm-test: jobs $ids did not end in 600 s" >&2
  return 1
}

task_state() {  # task_state ARRAY_ID TASK -> COMPLETED, FAILED, CANCELLED, ...
  scontrol -o show job "$1_$2" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'
}

cd "$WORK"

# ---- 0. the test Slurm is its own: its slurm.conf, never the machine's
check "SLURM_CONF is the test Slurm's own file, not /etc/slurm/slurm.conf" \
  bash -c "[[ '$SLURM_CONF' != /etc/slurm/* && -s '$SLURM_CONF' ]]"
check "no /etc/slurm/slurm.conf written by a refshape script" \
  bash -c "! grep -qs 'written by refshape' /etc/slurm/slurm.conf"

# ---- 1. the same summary as the local engine
cat >grid.yaml <<EOF
base: $WOOD
set: {duration: 2.4, record.pose_rate: 0, record.level: metrics}
axes:
  - {key: strategy.shaper.k, values: [20, 50, 80]}
  - {key: trajectory.contact_velocity, values: [0.05, 0.1, 0.15, 0.2]}
EOF
"$EXE" sweep grid.yaml --out local --jobs 2 2>local.err
rc=0
"$EXE" sweep grid.yaml --out cluster --engine slurm --tasks 3 --wait 2>cluster.err || rc=$?
check "12 points via slurm --wait: exit 0" test "$rc" = 0
check "12 points via slurm --wait: summary.csv equals the local one" cmp local/summary.csv cluster/summary.csv
check "12 points via slurm --wait: 12 ok rows" test "$(grep -c ',ok,' cluster/summary.csv)" = 12
check "timing.csv beside it, 12 rows with a wall time" \
  test "$(awk -F, 'NR > 1 && $3 != ""' cluster/timing.csv | wc -l)" = 12
echo "slurm-test: part 1 in $((SECONDS - T0)) s"

# ---- 2. a task cancelled while it runs; the same command again completes exactly what is missing
# 30 s simulated a point (~0.5 s on an idle core, not 0.04 s): the task is still at its two points
# when scancel reaches it, on a fast idle host too.
cat >cancel.yaml <<EOF
base: $WOOD
set: {duration: 30, record.pose_rate: 0, record.level: metrics}
axes:
  - {key: strategy.shaper.k, values: [10, 20, 30, 40, 50, 60, 70, 80]}
EOF
"$EXE" sweep cancel.yaml --out cancel --engine slurm --tasks 4 2>cancel1.err
array=$(awk '$1 == "array" {print $2}' cancel/slurm/jobs.txt)
# Task 3 runs points 3 and 7 (strided); cancelled as soon as its first run has started.
for _ in $(seq 3000); do [[ -e cancel/runs/0003.log ]] && break; sleep 0.1; done  # guard: 300 s
check "task 3 started" test -e cancel/runs/0003.log
scancel "${array}_3"
wait_jobs cancel
check "the cancelled task is CANCELLED" test "$(task_state "$array" 3)" = CANCELLED
missing=$(paste -sd' ' cancel/unfinished.txt)
check "the merge lists the cancelled task's points as unfinished ($missing)" \
  bash -c "[[ '$missing' == '3 7' || '$missing' == '7' ]]"
check "the merge wrote the summary with them pending" test "$(grep -c ',pending,' cancel/summary.csv)" = "$(wc -l <cancel/unfinished.txt)"
ls cancel/shards >before.txt
rc=0
"$EXE" sweep cancel.yaml --out cancel --engine slurm --tasks 4 --wait 2>cancel2.err || rc=$?
check "the same command again: exit 0" test "$rc" = 0
check "... and 8 ok rows" test "$(grep -c ',ok,' cancel/summary.csv)" = 8
ls cancel/shards | grep -vxF -f before.txt | sed 's|^|cancel/shards/|' >new.txt || true
ran=$(xargs cat <new.txt | grep -v '^index' | cut -d, -f1 | sort -n | paste -sd' ')
check "... which ran exactly the missing points ($ran)" test "$ran" = "$missing"
echo "slurm-test: part 2 in $((SECONDS - T0)) s"

# ---- 3. a failing point is reported, a diverging point is a result
cat >faults.yaml <<EOF
base: $HUMAN
set: {record.pose_rate: 0, record.level: metrics, trajectory.contact_velocity: 0.3}
mode: zip
axes:
  - {key: duration, values: [1.2, 100, 1.2]}
  - {key: physics.dt, values: [0.001, 0.00001, 0.001]}
  - {key: obstacle.forearm.mass, values: [2.0, 2.0, 1.0e-4]}
EOF
rc=0
"$EXE" sweep faults.yaml --out faults --engine slurm --tasks 3 --wait 2>faults.err || rc=$?
array=$(awk '$1 == "array" {print $2}' faults/slurm/jobs.txt)
check "faults: exit 1" test "$rc" = 1
check "faults: point 0 ok" grep -q '^0,runs/0000,ok,' faults/summary.csv
check "faults: point 1 failed (invalid point)" grep -q '^1,runs/0001,"\?failed: invalid point' faults/summary.csv
check "faults: point 2 diverged, with its metrics" grep -q '^2,runs/0002,diverged: ' faults/summary.csv
check "faults: the merge names the failed point" grep -q 'run 0001 failed: invalid point' faults.err
check "faults: the failing task is FAILED" test "$(task_state "$array" 1)" = FAILED
check "faults: the diverging task is COMPLETED" test "$(task_state "$array" 2)" = COMPLETED
check "faults: only the failed point is unfinished" test "$(paste -sd' ' faults/unfinished.txt)" = 1
check "faults: the diverged run's folder is kept" test -s faults/runs/0002/metrics.json
# Again: only the failed point is submitted (and fails again); the diverged one is not rerun.
ls faults/shards >before.txt
rc=0
"$EXE" sweep faults.yaml --out faults --engine slurm --wait 2>faults2.err || rc=$?
check "faults again: exit 1" test "$rc" = 1
ls faults/shards | grep -vxF -f before.txt | sed 's|^|faults/shards/|' >new.txt || true
ran=$(xargs cat <new.txt | grep -v '^index' | cut -d, -f1 | sort -n | paste -sd' ')
check "faults again: only the failed point ran ($ran)" test "$ran" = 1

echo "slurm-test: $( ((FAILED)) && echo FAILED || echo passed ) in $((SECONDS - T0)) s"
exit "$FAILED"
