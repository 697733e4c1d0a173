#!/usr/bin/env bash
# `refshape sweep` across two hosts (scripts/slurm-hosts.sh: node1 and node2 made of namespaces,
# submitting from ctl): the scale-out guarantees that only several hosts can show. Run by .ci/run
# after `bash scripts/slurm-hosts.sh start`; about a minute on 2 cores.
#
#   bash scripts/slurm-hosts-test.sh [REFSHAPE]      (default: build/release/bin/refshape)
#
#   1. locks across hosts: while shards run on node1 and node2, a merge on node2 and one on ctl are
#      refused with the same message naming both live shards (not the finished plan); afterwards the
#      merge runs
#   2. stable shards: a throttled array (held, then released task by task) with a merge between its
#      tasks on node2: every point runs exactly once, the summary equals a local sweep's
#   3. leftovers: a shard killed with SIGKILL on node1 leaves a temporary; the merge on node2 keeps
#      it and names node1; a shard on node2 does not compute that point beside it; --clean-host
#      node1 removes it; the sweep then completes with the local summary
#   4. duplicates: the same shard started on node1 and node2 at once: no point is lost, a point
#      computed by both is named by the merge, the summary equals the local one
#   5. names: a shard in its own PID namespace writes a shard file of its own (the namespace in the
#      name); a shard with nothing left to run prints the name of a file that exists
# Exit 0 if all pass; the work folder is kept when one fails (its path is printed).
set -euo pipefail
cd "$(dirname "$0")/.."
EXE=$(realpath "${1:-build/release/bin/refshape}")
[[ -x $EXE ]] || { echo "slurm-hosts-test: $EXE is not an executable" >&2; exit 2; }
HOSTS="bash $(pwd)/scripts/slurm-hosts.sh"
$HOSTS status >/dev/null || { echo "slurm-hosts-test: no cluster (bash scripts/slurm-hosts.sh start)" >&2; exit 2; }
WOOD=$(realpath scenarios/wood_contact.yaml)
WORK=$(mktemp -d /tmp/refshape-hosts-test.XXXXXX)
chmod 0755 "$WORK"
FAILED=0
T0=$SECONDS
BG=()

on() { $HOSTS on "$@"; }
cleanup() {
  local pid ids
  for pid in "${BG[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  ids=$(cat "$WORK"/*/slurm/jobs.txt 2>/dev/null | awk '{print $2}' | tr '\n' ' ')
  [[ -n $ids ]] && on ctl scancel $ids 2>/dev/null || true
  if ((FAILED == 0 && $1 == 0)); then rm -rf "$WORK"; else echo "slurm-hosts-test: evidence kept in $WORK" >&2; fi
}
trap 'cleanup $?' EXIT

check() {  # check DESCRIPTION COMMAND...
  local what=$1
  shift
  if "$@"; then
    echo "slurm-hosts-test: ok: $what"
  else
    echo "slurm-hosts-test: FAIL: $what" >&2
    FAILED=1
  fi
}

# Waits (at most `$1` seconds: a guard against a hang, generous for a loaded host) until `ARGS` holds.
wait_until() {
  local limit=$1
  shift
  for _ in $(seq $((limit * 10))); do "$@" && return 0; sleep 0.1; done
  return 1
}
has_file() { compgen -G "$1" >/dev/null; }
holders_on_both() { test "$(ls "$1/.sweep.holders" 2>/dev/null | grep -c '^node[12]-')" = 2; }
jobs_done() {  # no job of the folder's last submission is queued or running
  local ids
  ids=$(awk '{print $2}' "$1/slurm/jobs.txt" | paste -sd,)
  [[ -z $(on ctl squeue -h -j "$ids" 2>/dev/null) ]]
}
# The point indices of every row of every shard file of a folder (one a line, sorted).
shard_points() { cat "$1"/shards/*.csv | grep -v '^index' | cut -d, -f1 | sort -n; }
# The message of a refusal, without the folder it names first.
message() { sed -n 's/^refshape: error: [^:]*: //p' "$1"; }

cd "$WORK"
sweep_file() {  # sweep_file NAME K_VALUES DURATION
  cat >"$1.yaml" <<EOS
base: $WOOD
set: {duration: $3, record.pose_rate: 0, record.level: metrics}
axes:
  - {key: strategy.shaper.k, values: [$2]}
EOS
}

# ---- 1. locks across hosts
# 16 points of 30 s simulated (~0.5 s each on an idle core): each shard runs for seconds, so both
# merges below are made while the shards hold the folder, on a fast idle host too.
sweep_file locks "10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160" 30
"$EXE" sweep locks.yaml --out locks-local --jobs 2 2>locks-local.err
on ctl "$EXE" sweep locks.yaml --out locks --engine slurm --tasks 2 --sbatch=--cpus-per-task=2 2>locks-submit.err
check "two shards running on node1 and node2" wait_until 300 holders_on_both locks
rc2=0; on node2 "$EXE" sweep locks.yaml --out locks --merge 2>locks-merge-node2.err || rc2=$?
rcc=0; on ctl "$EXE" sweep locks.yaml --out locks --merge 2>locks-merge-ctl.err || rcc=$?
check "the shards still ran after both merges (else the points are too short to test the lock)" holders_on_both locks
check "a merge on node2 beside them: exit 2" test "$rc2" = 2
check "a merge on ctl beside them: exit 2" test "$rcc" = 2
check "both name the shard on node1" grep -q 'shard [01]/2 on node1 (pid' locks-merge-node2.err
check "both name the shard on node2" grep -q 'shard [01]/2 on node2 (pid' locks-merge-ctl.err
check "neither names the finished plan" bash -c "! grep -q 'slurm submission' locks-merge-node2.err locks-merge-ctl.err"
check "node2 and ctl say the same" test "$(message locks-merge-node2.err | sed 's/ \[another host[^]]*\]//g')" = \
  "$(message locks-merge-ctl.err | sed 's/ \[another host[^]]*\]//g')"
check "the array and its merge end" wait_until 600 jobs_done locks
check "16 ok rows, the local summary byte for byte" cmp locks/summary.csv locks-local/summary.csv
check "no holder left" test -z "$(ls -A locks/.sweep.holders)"
echo "slurm-hosts-test: part 1 in $((SECONDS - T0)) s"

# ---- 2. merges between shards change no shard's points
# By hand across hosts: plan on ctl, shard 1/2 on node1, merge on node2, shard 0/2 on node1, merge
# on ctl (before, the first merge rewrote the list the shards index into: points were never run).
sweep_file stable "5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60" 1.2
"$EXE" sweep stable.yaml --out stable-local --jobs 2 2>stable-local.err
on ctl "$EXE" sweep stable.yaml --out stable --plan 2>/dev/null
on node1 "$EXE" sweep stable.yaml --out stable --shard 1/2 2>/dev/null
rc=0; on node2 "$EXE" sweep stable.yaml --out stable --merge 2>stable-merge1.err || rc=$?
check "the merge between the shards: exit 1, half of the points missing" test "$rc" = 1 -a "$(wc -l <stable/unfinished.txt)" = 6
on node1 "$EXE" sweep stable.yaml --out stable --shard 0/2 2>/dev/null
rc=0; on ctl "$EXE" sweep stable.yaml --out stable --merge 2>stable-merge2.err || rc=$?
check "then every point has a result: exit 0" test "$rc" = 0
check "every point ran exactly once" test "$(shard_points stable | paste -sd' ')" = "$(seq 0 11 | paste -sd' ')"
check "the local summary byte for byte" cmp stable/summary.csv stable-local/summary.csv
# A throttled array (one task at a time) with a user's merges on node2 all along: refused while a
# task runs (exit 2), run between the tasks (exit 1); no point is lost or run twice.
on ctl "$EXE" sweep stable.yaml --out throttled --engine slurm --tasks 3 --throttle 1 2>/dev/null
merged=0 refused=0
while ! jobs_done throttled; do
  rc=0; on node2 "$EXE" sweep stable.yaml --out throttled --merge 2>/dev/null || rc=$?
  case $rc in 2) refused=$((refused + 1)) ;; *) merged=$((merged + 1)) ;; esac
  sleep 0.2
done
echo "slurm-hosts-test: merges on node2 during the array: $merged ran, $refused refused (a task was running)"
check "the throttled array: every point ran exactly once" test "$(shard_points throttled | paste -sd' ')" = "$(seq 0 11 | paste -sd' ')"
check "... the local summary byte for byte" cmp throttled/summary.csv stable-local/summary.csv
check "... unfinished.txt is empty" test ! -s throttled/unfinished.txt
echo "slurm-hosts-test: part 2 in $((SECONDS - T0)) s"

# ---- 3. what a dead host left: kept, named, removed by --clean-host
# 60 s simulated a point (~1 s on an idle core): node1 is killed while it computes point 0, on a
# fast idle host too.
sweep_file dead "10, 20, 30, 40" 60
"$EXE" sweep dead.yaml --out dead-local --jobs 2 2>dead-local.err
on ctl "$EXE" sweep dead.yaml --out dead --plan 2>/dev/null
on node1 "$EXE" sweep dead.yaml --out dead --shard 0/1 --jobs 1 2>dead-node1.err &
BG+=($!)
check "node1's shard is running point 0" wait_until 300 has_file 'dead/runs/.claim-0000.*'
# node1 dies: every refshape process on it is killed at once.
for pid in $(ip netns pids refshape-node1); do
  [[ $(cat /proc/"$pid"/comm 2>/dev/null) == refshape ]] && kill -KILL "$pid" 2>/dev/null || true
done
wait "${BG[-1]}" 2>/dev/null || true
check "its claim of point 0 is left" has_file 'dead/runs/.claim-0000.*'
rc=0; on node2 "$EXE" sweep dead.yaml --out dead --merge 2>dead-merge.err || rc=$?
check "the merge on node2: exit 1" test "$rc" = 1
check "... keeps node1's claim" has_file 'dead/runs/.claim-0000.*'
check "... and names node1 and --clean-host" grep -q 'of host node1 (.*--clean-host HOST' dead-merge.err
on node2 "$EXE" sweep dead.yaml --out dead --shard 0/1 2>dead-node2.err || true
check "a shard on node2 does not compute point 0 beside it" grep -q 'run 0000 is being computed by another process (on another host' dead-node2.err
rc=0; on node2 "$EXE" sweep dead.yaml --out dead --clean-host node1 2>dead-clean.err || rc=$?
check "--clean-host node1: exit 0, what it left removed" test "$rc" = 0 -a -z "$(ls -A dead/runs | grep '^\.')"
check "... and node1's holder record" test -z "$(ls dead/.sweep.holders | grep '^node1-')"
on node2 "$EXE" sweep dead.yaml --out dead --shard 0/1 2>/dev/null
rc=0; on node2 "$EXE" sweep dead.yaml --out dead --merge 2>dead-merge2.err || rc=$?
check "then the sweep completes: exit 0, the local summary" test "$rc" = 0
check "... byte for byte" cmp dead/summary.csv dead-local/summary.csv
echo "slurm-hosts-test: part 3 in $((SECONDS - T0)) s"

# ---- 4. the same shard on two hosts at once
sweep_file twice "10, 20, 30, 40, 50, 60" 2.4
"$EXE" sweep twice.yaml --out twice-local --jobs 2 2>twice-local.err
"$EXE" sweep twice.yaml --out twice --plan 2>/dev/null
on node1 "$EXE" sweep twice.yaml --out twice --shard 0/1 --jobs 1 2>twice-node1.err &
p1=$!
on node2 "$EXE" sweep twice.yaml --out twice --shard 0/1 --jobs 1 2>twice-node2.err &
p2=$!
BG+=("$p1" "$p2")
wait "$p1" "$p2"
rc=0; on ctl "$EXE" sweep twice.yaml --out twice --merge 2>twice-merge.err || rc=$?
check "no point lost: the merge exits 0" test "$rc" = 0
check "the local summary byte for byte" cmp twice/summary.csv twice-local/summary.csv
ran_twice=$(shard_points twice | uniq -d | paste -sd' ')
named=$(sed -n 's/.*run \([0-9]*\) was computed twice at once.*/\1/p' twice-merge.err | sed 's/^0*\([0-9]\)/\1/' | paste -sd' ')
skipped=$(cat twice-node1.err twice-node2.err | grep -c 'is being computed by another process' || true)
echo "slurm-hosts-test: computed by both: '${ran_twice}', named by the merge: '${named}', avoided: $skipped"
check "every point computed by both shards is named by the merge" test "$named" = "$ran_twice"
echo "slurm-hosts-test: part 4 in $((SECONDS - T0)) s"

# ---- 5. shard file names across PID namespaces; a printed name is a file
root_ns=$(readlink /proc/self/ns/pid | tr -dc 0-9)
on node1 unshare --pid --fork --mount-proc "$EXE" sweep twice.yaml --out twice --shard 0/1 2>names.err
printed=$(sed -n 's/.* -> \(.*\)$/\1/p' names.err | tail -1)
check "a shard with nothing to run prints a file that exists ($printed)" test -f "$printed"
check "its name holds its own PID namespace" bash -c "[[ \$(basename '$printed') == shard-0-of-1-node1-* && \$(basename '$printed') != *-$root_ns-* ]]"

echo "slurm-hosts-test: $( ((FAILED)) && echo FAILED || echo passed ) in $((SECONDS - T0)) s"
exit "$FAILED"
