#!/bin/bash
# A run killed (SIGKILL, as by a node failure or a scheduler's hard limit) in
# the middle of a checkpoint write must lose nothing but that checkpoint: the
# previous checkpoint is intact, --restart latest skips the half-written
# .tmp, and the restarted run finishes with the state of a run never killed.
#
#   bash tests/kill_during_checkpoint.sh SPLITSPH_BINARY SOURCE_DIR
#
# The scene: tests/cases/dambreak_checkpoints.yaml (the dam break to t = 1,
# a checkpoint every 0.2 s, the newest 5 kept, no snapshots).
# 1. the dam break on 2 ranks, checkpoints every 0.2 s, to step 400 (t ~ 0.38):
#    checkpoints at t = 0, 0.2 and the end, the newest (checkpoint_N) is kept;
# 2. --restart latest with SPLITSPH_CHECKPOINT_DELAY_SECONDS=30: the write of
#    checkpoint_N+1 (t = 0.4) sleeps with its .tmp open; once the .tmp is
#    there and rank 0 says it sleeps, kill -9 the ranks and mpirun;
# 3. --restart latest on 1 rank to t = 1 must start from checkpoint_N (still
#    byte for byte as before) and exit 0, and end identical
#    (compare_snapshots.py --no-attrs) to one uninterrupted run to t = 1.
# Prints one line per check and 'N passed, M failed'; exits 1 on any failure.
set -u

if [[ $# -ne 2 ]]; then
  echo "usage: $0 SPLITSPH_BINARY SOURCE_DIR" >&2
  exit 2
fi
BIN=$1
SRC=$2
[[ -x $BIN ]] || { echo "$0: $BIN: not an executable" >&2; exit 2; }
CASE=$SRC/tests/cases/dambreak_checkpoints.yaml
[[ -f $CASE ]] || { echo "$0: $SRC: no tests/cases/dambreak_checkpoints.yaml (give the source tree)" >&2; exit 2; }

export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
unset SPLITSPH_CHECKPOINT_DELAY_SECONDS
MPIRUN=(mpirun --oversubscribe)
LIMIT=120  # seconds per run or wait

TMP=$(mktemp -d "${TMPDIR:-/tmp}/kill_during_checkpoint.XXXXXX") || exit 2
pid=""
trap '[[ -n $pid ]] && kill -9 $(pgrep -P $pid) $pid 2>/dev/null; rm -rf "$TMP"' EXIT
OUT=$TMP/run
CK=$OUT/checkpoints
ARGS=(run "$CASE")

passed=0
failed=0
pass() { passed=$((passed + 1)); echo "ok    $1"; }
fail() { failed=$((failed + 1)); echo "FAIL  $1${2:+: $2}"; }
finish() {
  echo "$passed passed, $failed failed"
  [[ $failed -eq 0 ]]
  exit
}
# wait_for SECONDS COMMAND...: until COMMAND succeeds; false on time-out.
wait_for() {
  local end=$((SECONDS + $1))
  shift
  until "$@"; do
    [[ $SECONDS -lt $end ]] || return 1
    sleep 0.05
  done
}

# 1. Two complete checkpoints.
timeout $LIMIT "${MPIRUN[@]}" -np 2 "$BIN" "${ARGS[@]}" --set time.max_steps=400 --out "$OUT" > "$TMP/first.log" 2>&1
rc=$?
LAST=$(ls "$CK"/checkpoint_*.h5 2>/dev/null | tail -1)
n=$(basename "$LAST" .h5)
n=${n#checkpoint_}
if [[ $rc -eq 0 && -n $LAST ]]; then
  pass "first run: exit 0, newest checkpoint $(basename "$LAST")"
else
  fail "first run" "exit $rc, checkpoints: $(ls "$CK" 2>/dev/null | tr '\n' ' ')"
  sed -n '1,10s/^/        /p' "$TMP/first.log"
  finish
fi
cp "$LAST" "$TMP/before.h5"
NEXT=$CK/$(printf "checkpoint_%06d.h5" $((10#$n + 1)))

# 2. SIGKILL during the next write.
SPLITSPH_CHECKPOINT_DELAY_SECONDS=30 "${MPIRUN[@]}" -np 2 "$BIN" "${ARGS[@]}" --out "$OUT" --restart latest \
  > "$TMP/killed.log" 2>&1 &
pid=$!
TMPFILE=$NEXT.tmp
if wait_for 60 test -f "$TMPFILE" && wait_for 30 grep -q "sleeping .* before closing '$TMPFILE'" "$TMP/killed.log"; then
  pass "second run: $(basename "$TMPFILE") being written (rank 0 sleeps in the write)"
else
  fail "second run" "no $(basename "$TMPFILE") with rank 0 sleeping in the write"
  sed -n '1,10s/^/        /p' "$TMP/killed.log"
  finish
fi
ranks=$(pgrep -P $pid)
kill -9 $ranks $pid
wait $pid 2>/dev/null
pid=""
# The ranks still running (zombies count as gone).
alive() { local r; for r in $ranks; do grep -qs '^State:[[:space:]]*[^Z]' /proc/$r/status && echo $r; done; }
gone() { [[ -z $(alive) ]]; }
wait_for 10 gone
if [[ -n $ranks ]] && gone; then
  pass "kill -9 of mpirun and its ranks ($(echo $ranks)) during the write"
else
  fail "kill -9" "ranks '$(echo $ranks)', still running: $(alive | tr '\n' ' ')"
fi
if [[ -f $TMPFILE && ! -f $NEXT ]]; then
  pass "the killed write left only $(basename "$TMPFILE")"
else
  fail "after the kill" "checkpoints: $(ls "$CK" | tr '\n' ' ')"
fi
if cmp -s "$TMP/before.h5" "$LAST"; then
  pass "$(basename "$LAST") unchanged, byte for byte"
else
  fail "$(basename "$LAST")" "changed or gone"
fi

# 3. Restart from latest: checkpoint_N, to the end, as if never killed.
timeout $LIMIT "${MPIRUN[@]}" -np 1 "$BIN" "${ARGS[@]}" --out "$OUT" --restart latest > "$TMP/restart.log" 2>&1
rc=$?
from=$(grep -o 'restarted from [^:]*' "$TMP/restart.log" | sed 's/restarted from //')
if [[ $rc -eq 0 ]]; then pass "restart --restart latest: exit 0"; else fail "restart" "exit $rc"; sed -n '1,10s/^/        /p' "$TMP/restart.log"; fi
if [[ $from == "$LAST" ]]; then
  pass "latest was $(basename "$LAST"), not the .tmp"
else
  fail "latest" "restarted from '$from'"
fi
timeout $LIMIT "${MPIRUN[@]}" -np 2 "$BIN" "${ARGS[@]}" --out "$TMP/reference" --quiet > "$TMP/reference.log" 2>&1
rc=$?
a=$(ls "$TMP"/reference/checkpoints/checkpoint_*.h5 2>/dev/null | tail -1)
b=$(ls "$CK"/checkpoint_*.h5 | tail -1)
if [[ $rc -eq 0 ]] && /usr/bin/python3 "$SRC/tools/compare_snapshots.py" "$a" "$b" --no-attrs > "$TMP/compare.log" 2>&1; then
  pass "final state identical to an uninterrupted run ($(basename "$b"))"
else
  fail "final state" "reference exit $rc; $(tail -3 "$TMP/compare.log" | tr '\n' ' ')"
fi
finish
