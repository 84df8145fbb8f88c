#!/bin/bash
# probes/points.csv across a restart: truncated after the checkpoint's time
# and continued, it must be the same text as the uninterrupted run's.
#
#   bash tests/probes_restart.sh SPLITSPH_BINARY SOURCE_DIR
#
# 1. the tank at rest on 1 rank to t = 0.04 s, a checkpoint every 0.02 s,
#    point probes every 3 steps (tests/cases/hydrostatic_probes_restart.yaml):
#    the reference points.csv;
# 2. the same folder restarted on 2 ranks from checkpoint_000001.h5 (step
#    196, t = 0.02004 s, mid-run; checkpoint_000000.h5 is the one after
#    step 1): the rows written after it are dropped and
#    written again, by another rank count, to the same end;
# 3. points.csv equal byte for byte to the reference, and the restart did
#    have rows to drop;
# 4. tools/plot_probes.py draws it.
set -u
if [[ $# -ne 2 ]]; then
  echo "usage: $0 SPLITSPH_BINARY SOURCE_DIR" >&2
  exit 2
fi
BIN=$1
SRC=$2
[[ -x $BIN ]] || { echo "$0: $BIN: not an executable" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/probes_restart.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
LIMIT=120

ARGS=(run "$SRC/tests/cases/hydrostatic_probes_restart.yaml" --quiet --out "$TMP/run")

timeout $LIMIT mpirun --oversubscribe -np 1 "$BIN" "${ARGS[@]}" || { echo "FAIL: first run exited $?"; exit 1; }
cp "$TMP/run/probes/points.csv" "$TMP/reference.csv"
CKPT="$TMP/run/checkpoints/checkpoint_000001.h5"
[[ -f $CKPT ]] || { echo "FAIL: no $CKPT"; exit 1; }
timeout $LIMIT mpirun --oversubscribe -np 2 "$BIN" "${ARGS[@]}" --restart "$CKPT" ||
  { echo "FAIL: restarted run exited $?"; exit 1; }

rows=$(($(wc -l < "$TMP/reference.csv") - 1))
# Rows at or before the checkpoint time (the first column) are the ones kept.
kept=$(awk -F, 'NR > 1 && $1 + 0 <= 0.02 { n++ } END { print n + 0 }' "$TMP/reference.csv")
if ! cmp -s "$TMP/reference.csv" "$TMP/run/probes/points.csv"; then
  echo "FAIL: points.csv after the restart differs from the uninterrupted run:"
  diff "$TMP/reference.csv" "$TMP/run/probes/points.csv" | head -5
  exit 1
fi
if ((kept == 0 || kept >= rows)); then
  echo "FAIL: expected rows on both sides of the checkpoint ($kept of $rows before t = 0.02 s)"
  exit 1
fi
/usr/bin/python3 "$SRC/tools/plot_probes.py" "$TMP/run" -o "$TMP/probes.png" --probes mid,floor >/dev/null &&
  [[ -s $TMP/probes.png ]] || { echo "FAIL: tools/plot_probes.py"; exit 1; }
echo "ok: points.csv identical after a 1 -> 2 rank restart ($rows rows, $((rows - kept)) rewritten)"
