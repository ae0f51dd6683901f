#!/usr/bin/env bash
# A study as a Slurm job array on a real single-node cluster (tests/slurm/cluster.sh): 4 shards and the
# merge job submitted by scripts/slurm/aplnav-slurm; one task is requeued while it runs (as preemption
# or a failed node requeues it) and another is cancelled with scancel while it runs and requeued by
# hand, after which the merge is resubmitted (aplnav-slurm remerge: Slurm never fulfils afterok after
# a cancelled task). Every wait is bounded. The merged folder must hold the same files, byte for byte,
# as the same study run locally. Usage: slurm_test.sh APLNAV SOURCE_DIR
set -uo pipefail
aplnav=$(realpath "${1:?aplnav binary}")
src=$(realpath "${2:?source dir}")
tmp=$(mktemp -d /tmp/aplnav-slurm-test.XXXXXX)
chmod 755 "$tmp"  # munged runs as the munge user and must reach its folder inside
cluster=$tmp/cluster
fail() {
  echo "FAILED: $*" >&2
  for f in "$tmp"/run/slurm/*.out; do [ -f "$f" ] && { echo "---- $f" >&2; tail -n 20 "$f" >&2; }; done
  for f in "$cluster"/slurmctld.log "$cluster"/slurmd.log; do
    [ -f "$f" ] && { echo "---- $f (last lines)" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}
cleanup() {
  bash "$src/tests/slurm/cluster.sh" stop "$cluster"
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

bash "$src/tests/slurm/cluster.sh" start "$cluster" || { echo "FAILED: the cluster did not start" >&2; exit 1; }
export SLURM_CONF=$cluster/slurm.conf

# a study whose tasks take a few seconds each (the global time ratio is the slow part), so that a task
# is caught mid-way: the facility, 8 participants, 2 per shard
flags=(--participants 8 --iterations 12 --no-plots --seed 3)
"$aplnav" study "${flags[@]}" --jobs 2 --out "$tmp/local" >/dev/null || fail "the local study failed"

bash "$src/scripts/slurm/aplnav-slurm" study --shards 4 --out "$tmp/run" --aplnav "$aplnav" -- "${flags[@]}" \
  > "$tmp/submit.txt" || fail "aplnav-slurm did not submit"
cat "$tmp/submit.txt"
array=$(awk '$1 == "array" {print $2}' "$tmp/run/slurm/jobs")
merge=$(awk '$1 == "merge" {print $2}' "$tmp/run/slurm/jobs")
[ -n "$array" ] && [ -n "$merge" ] || fail "no job ids in $tmp/run/slurm/jobs"

# state of one array task (empty once it has left the queue)
state() { squeue -h -j "${array}_$1" -o '%T' 2>/dev/null | head -n 1; }
# waits until task $1 runs and has written part of a session log, then returns
wait_mid_way() {
  for _ in $(seq 1 600); do
    if [ "$(state "$1")" = RUNNING ] && compgen -G "$tmp/run/shards/$1/logs/*.jsonl" >/dev/null; then return 0; fi
    sleep 0.1
  done
  fail "task $1 never ran mid-way (state: $(state "$1"))"
}

# a requeued job is held for about two minutes before it may start again: start it now, once it is
# pending again
start_now() {
  for _ in $(seq 1 100); do
    if [ "$(state "$1")" = PENDING ] && scontrol update jobid="${array}_$1" StartTime=now >/dev/null 2>&1; then return 0; fi
    sleep 0.1
  done
  echo "note: could not move task $1's start forward (state: $(state "$1")); it starts when Slurm releases it"
}

# task 0: requeued while it runs (what Slurm does on preemption or a node failure with --requeue)
wait_mid_way 0
scontrol requeue "${array}_0" || fail "scontrol requeue ${array}_0"
start_now 0
echo "requeued task 0 mid-way"
# task 1: cancelled with scancel while it runs, then requeued by hand
wait_mid_way 1
scancel "${array}_1" || fail "scancel ${array}_1"
for _ in $(seq 1 100); do [ -z "$(state 1)" ] && break; sleep 0.1; done
scontrol requeue "${array}_1" || fail "scontrol requeue of the cancelled ${array}_1"
start_now 1
echo "cancelled and requeued task 1 mid-way"
bash "$src/scripts/slurm/aplnav-slurm" remerge "$tmp/run" || fail "aplnav-slurm remerge"
merge=$(awk '$1 == "merge" {print $2}' "$tmp/run/slurm/jobs")

# everything ends within a bound
for _ in $(seq 1 900); do
  [ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && echo "all jobs left the queue" ||
  { squeue >&2; fail "jobs still queued after 180 s"; }
grep -q "restart 1" "$tmp/run/slurm/shard-0.out" || fail "task 0 did not run again after its requeue"
grep -q "restart 1" "$tmp/run/slurm/shard-1.out" || fail "task 1 did not run again after its requeue"
[ -f "$tmp/run/results.txt" ] || fail "the merge job wrote no results.txt"

# the merged study is the local one, byte for byte
for f in participants.csv results.txt; do
  cmp "$tmp/local/$f" "$tmp/run/$f" || fail "$f differs from the local run"
done
for d in logs rules; do
  diff -r "$tmp/local/$d" "$tmp/run/$d" >/dev/null || fail "$d/ differs from the local run"
done
echo "PASSED: the merged Slurm study equals the local run (logs, rules, participants.csv, results.txt)"
