#!/bin/bash
# A chain of interrupted jobs, simulated on this machine: what slurm_run.sh /
# pbs_run.sh do on a cluster, with "the wall-time limit" a few seconds long.
#   jobscripts/local_chain.sh [NP1 NP2 ...]        (default: 2 3 1)
# The dam break with dynamic refinement (2500 steps) is run once without a
# break into WORK/full, and then as a chain of jobs into WORK/chain: job k
# runs on the k-th rank count of the list (cycling), restarts with
# --restart latest (but the first), and STOP_AFTER seconds after it starts
# stepping it is stopped, by an OUT/STOP file (even jobs) or by SIGTERM to
# its ranks (odd jobs); it checkpoints and exits 3, and the next job goes on,
# until one exits 0. Then the final checkpoints of both must be identical
# (tools/compare_snapshots.py: particle fields and root attributes but those
# that depend on the rank count or the wall clock). Prints PASS or FAIL; exit
# status 0 on PASS. Environment: SPLITSPH (default build/splitsph), WORK
# (default out/local_chain, removed first), STOP_AFTER (default 1.5 s), STEPS
# (default 2500), MIN_STOPS (default 1: fewer interruptions is a FAIL).
set -u
cd "$(dirname "$0")/.."
SPLITSPH=${SPLITSPH:-build/splitsph}
WORK=${WORK:-out/local_chain}
STOP_AFTER=${STOP_AFTER:-1.5}
STEPS=${STEPS:-2500}
MIN_STOPS=${MIN_STOPS:-1}
MAX_JOBS=40
NPS=("$@")
[ ${#NPS[@]} -eq 0 ] && NPS=(2 3 1)
ARGS=(run cases/dambreak.yaml --set refinement.mode=dynamic --set time.max_steps=$STEPS)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPIRUN=(mpirun --oversubscribe)

fail() { echo "local_chain: FAIL: $*"; exit 1; }

rm -rf "$WORK"
mkdir -p "$WORK/chain"
start=$SECONDS

echo "local_chain: uninterrupted run on 1 rank -> $WORK/full"
"${MPIRUN[@]}" -np 1 "$SPLITSPH" "${ARGS[@]}" --out "$WORK/full" --quiet > "$WORK/full.log" 2>&1 ||
  fail "the uninterrupted run failed (see $WORK/full.log)"

OUT=$WORK/chain
k=0
while :; do
  [ $k -ge $MAX_JOBS ] && fail "not finished after $MAX_JOBS jobs"
  np=${NPS[k % ${#NPS[@]}]}
  restart=()
  [ $k -gt 0 ] && restart=(--restart latest)
  log=$OUT/job_$k.log
  rm -f "$OUT/STOP"
  "${MPIRUN[@]}" -np "$np" "$SPLITSPH" "${ARGS[@]}" --out "$OUT" "${restart[@]}" > "$log" 2>&1 &
  pid=$!
  # Rank 0 prints its first "step" line once every rank has its signal
  # handlers; from then on the job runs STOP_AFTER seconds.
  while kill -0 $pid 2>/dev/null && ! grep -q '^step ' "$log"; do sleep 0.05; done
  how=finished
  if kill -0 $pid 2>/dev/null; then
    sleep "$STOP_AFTER"
    if kill -0 $pid 2>/dev/null; then
      if [ $((k % 2)) -eq 0 ]; then
        how="STOP file"
        touch "$OUT/STOP"
      else
        how=SIGTERM
        ranks=$(pgrep -P $pid -x splitsph)
        [ -n "$ranks" ] && kill -TERM $ranks
      fi
    fi
  fi
  wait $pid
  rc=$?
  at=$(grep -o 'stopped at step [0-9]*' "$log" | grep -o '[0-9]*$')
  echo "local_chain: job $k on $np rank(s): exit $rc${at:+, stopped at step $at by $how}"
  [ $rc -eq 0 ] && break
  [ $rc -eq 3 ] || fail "job $k exited $rc (see $log)"
  k=$((k + 1))
done
[ $k -ge "$MIN_STOPS" ] || fail "$k interruptions, fewer than MIN_STOPS=$MIN_STOPS: lower STOP_AFTER or raise STEPS"

a=$(ls "$WORK"/full/checkpoints/checkpoint_*.h5 | tail -1)
b=$(ls "$OUT"/checkpoints/checkpoint_*.h5 | tail -1)
echo "local_chain: $((k + 1)) jobs, $((SECONDS - start)) s; comparing $a and $b"
# Each stopped job also writes a snapshot of its last state (off the
# schedule), so the snapshot numbering differs too.
/usr/bin/python3 tools/compare_snapshots.py "$a" "$b" --ignore-attrs attribute_checksums ranks_written refine_seconds \
  snapshot_index last_snapshot_time \
  rebalance_seconds rebalances particles_moved_by_rebalance checkpoint_index last_rebalance_imbalance_before \
  last_rebalance_imbalance_after last_rebalance_seconds last_rebalance_moved || fail "final states differ"
echo "local_chain: PASS"
