#!/bin/bash
# One error discipline (docs/user-guide.md, "Exit codes and failures"): a failure on one
# rank ends every rank within seconds with the cause's exit code, and a
# stopped run is restartable.
#
#   bash tests/failure_exits.sh SPLITSPH_BINARY SOURCE_DIR MODE NP
#
# MODE
#   blowup         SPLITSPH_FAULT=nan:20:1: exit 4 on every rank, the message
#                  names the particle, snapshots/blowup_000020.h5 written;
#   io_snapshot    SPLITSPH_FAULT=io:1:snapshot_000001: rank 1's write of the
#                  second snapshot fails: exit 5 within 30 s;
#   io_checkpoint  SPLITSPH_FAULT=io:1:checkpoint_000001: rank 1's write of the
#                  second checkpoint fails: exit 5 within 30 s, then
#                  --restart latest continues from checkpoint_000000 (exit 0);
#   sigterm | sigusr1 | stopfile
#                  the signal sent to one rank (rank processes are mpirun's
#                  children), or the STOP file: exit 3 after a checkpoint, and
#                  --restart latest finishes (exit 0).
# Prints one line per check and 'N passed, M failed'; exits 1 on any failure.
set -u
if [[ $# -ne 4 ]]; then
  echo "usage: $0 SPLITSPH_BINARY SOURCE_DIR MODE NP" >&2
  exit 2
fi
BIN=$1 SRC=$2 MODE=$3 NP=$4
[[ -x $BIN ]] || { echo "$0: $BIN: not an executable" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
unset SPLITSPH_FAULT SPLITSPH_CHECKPOINT_DELAY_SECONDS
TMP=$(mktemp -d "${TMPDIR:-/tmp}/failure_exits.XXXXXX") || exit 2
pid=""
trap '[[ -n $pid ]] && kill -9 $(pgrep -P $pid) $pid 2>/dev/null; rm -rf "$TMP"' EXIT
OUT=$TMP/run
LIMIT=30
# The dam break with a diagnostics row every step (tests/cases/dambreak_failures.yaml);
# each mode sets the end and the outputs it breaks or waits for.
ARGS=(run "$SRC/tests/cases/dambreak_failures.yaml" --out "$OUT")

passed=0 failed=0
pass() { passed=$((passed + 1)); echo "ok    $1"; }
fail() { failed=$((failed + 1)); echo "FAIL  $1"; sed -n '1,8s/^/        /p' "$TMP/stderr" 2>/dev/null; }

# run_timed LIMIT ENV... -- ARGS: runs mpirun in the background; sets rc, secs.
run_timed() {
  local limit=$1
  shift
  local t0=$SECONDS
  env "$@" mpirun --oversubscribe -np "$NP" "$BIN" "${ARGS[@]}" "${EXTRA[@]}" >"$TMP/stdout" 2>"$TMP/stderr" &
  pid=$!
  while kill -0 $pid 2>/dev/null && ((SECONDS - t0 < limit)); do sleep 0.2; done
  if kill -0 $pid 2>/dev/null; then
    kill -9 $(pgrep -P $pid) $pid 2>/dev/null
    wait $pid 2>/dev/null
    rc=124
  else
    wait $pid
    rc=$?
  fi
  pid=""
  secs=$((SECONDS - t0))
}

expect_rc() {  # NAME WANT
  if [[ $rc -eq $2 ]]; then pass "$1: exit $rc after ${secs} s"; else fail "$1: exit $rc after ${secs} s, want $2"; fi
}

# No rank may outlive the job.
no_leftovers() {
  if pgrep -f -- "--out $OUT" >/dev/null; then fail "$1: ranks still running"; else pass "$1: no rank left"; fi
}

restart_latest() {  # NAME FROM
  EXTRA=(--set time.max_steps=120 --restart latest)
  run_timed 120
  expect_rc "$1: --restart latest" 0
  if grep -q "restarted from .*$2" "$TMP/stdout" "$TMP/stderr" 2>/dev/null || [[ $2 == any ]]; then
    pass "$1: continued from $2"
  else
    fail "$1: did not continue from $2"
  fi
}

case $MODE in
  blowup)
    EXTRA=(--set time.max_steps=200)
    run_timed $LIMIT SPLITSPH_FAULT=nan:20:1
    expect_rc blowup 4
    no_leftovers blowup
    msg=$(grep "blow-up at step 20" "$TMP/stderr")
    if [[ -n $msg && $(grep -c "blow-up at step" "$TMP/stderr") -eq 1 ]] && echo "$msg" | grep -q "particle [0-9]* .*velocity_x = nan.*position ("; then
      pass "blowup: one message naming the particle: ${msg:0:120}"
    else
      fail "blowup: message"
    fi
    [[ -f $OUT/snapshots/blowup_000020.h5 ]] && pass "blowup: snapshots/blowup_000020.h5" || fail "blowup: no blowup_000020.h5"
    ;;
  io_snapshot)
    EXTRA=(--set time.max_steps=400 --set output.snapshot_every=0.02)
    run_timed $LIMIT SPLITSPH_FAULT=io:1:snapshot_000001
    expect_rc io_snapshot 5
    no_leftovers io_snapshot
    grep -q "rank 1: I/O error: .*snapshot_000001" "$TMP/stderr" && pass "io_snapshot: rank 1 names the file" ||
      fail "io_snapshot: message"
    ;;
  io_checkpoint)
    EXTRA=(--set time.max_steps=120 --set output.snapshot_every=0 --set output.checkpoint_every=0.02)
    run_timed $LIMIT SPLITSPH_FAULT=io:1:checkpoint_000001
    expect_rc io_checkpoint 5
    no_leftovers io_checkpoint
    grep -q "rank 1: I/O error: .*checkpoint_000001" "$TMP/stderr" && pass "io_checkpoint: rank 1 names the file" ||
      fail "io_checkpoint: message"
    [[ -f $OUT/checkpoints/checkpoint_000000.h5 && ! -f $OUT/checkpoints/checkpoint_000001.h5 ]] &&
      pass "io_checkpoint: checkpoint_000000.h5 kept, no checkpoint_000001.h5" || fail "io_checkpoint: checkpoints"
    restart_latest io_checkpoint checkpoint_000000.h5
    ;;
  sigterm | sigusr1 | stopfile)
    EXTRA=(--set time.max_steps=100000 --set output.snapshot_every=0 --set output.progress_interval=0.2)
    t0=$SECONDS
    mpirun --oversubscribe -np "$NP" "$BIN" "${ARGS[@]}" "${EXTRA[@]}" >"$TMP/stdout" 2>"$TMP/stderr" &
    pid=$!
    # Wait for the run to step (diagnostics rows), then interrupt it.
    while kill -0 $pid 2>/dev/null && ((SECONDS - t0 < LIMIT)); do
      [[ -f $OUT/diagnostics.csv && $(wc -l <"$OUT/diagnostics.csv") -gt 20 ]] && break
      sleep 0.2
    done
    ranks=($(pgrep -P $pid))
    case $MODE in
      sigterm) kill -TERM "${ranks[-1]}" ;;   # one rank only: the ranks agree
      sigusr1) kill -USR1 "${ranks[@]}" ;;
      stopfile) touch "$OUT/STOP" ;;
    esac
    while kill -0 $pid 2>/dev/null && ((SECONDS - t0 < 2 * LIMIT)); do sleep 0.2; done
    if kill -0 $pid 2>/dev/null; then kill -9 $(pgrep -P $pid) $pid; rc=124; else wait $pid; rc=$?; fi
    pid=""
    secs=$((SECONDS - t0))
    expect_rc "$MODE" 3
    ls "$OUT"/checkpoints/checkpoint_*.h5 >/dev/null 2>&1 && pass "$MODE: checkpoint written" || fail "$MODE: no checkpoint"
    [[ ! -e $OUT/STOP ]] && pass "$MODE: no STOP file left" || fail "$MODE: STOP file left"
    steps=$(tail -1 "$OUT/diagnostics.csv" | cut -d, -f1)
    EXTRA=(--set time.max_steps=$((steps + 20)) --set output.snapshot_every=0 --restart latest)
    run_timed 120
    expect_rc "$MODE: --restart latest" 0
    ;;
  *) echo "$0: unknown mode $MODE" >&2; exit 2 ;;
esac
echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
