#!/bin/bash
# No allocation per step: the dam break on one rank with its outputs off but
# the last diagnostics row (tests/cases/dambreak_outputs_off.yaml), 60 and 260
# steps, under a malloc-counting LD_PRELOAD shim; the difference over the 200
# extra steps must stay below 0.5 mallocs per step (measured: 0.0).
#   bash tests/alloc_per_step.sh SPLITSPH_BINARY SOURCE_DIR SHIM_LIBRARY
set -u
BIN=$1
SRC=$2
SHIM=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
count() {  # steps -> mallocs of the run
  rm -f "$work"/count.*
  MALLOC_COUNT_OUT="$work/count" LD_PRELOAD="$SHIM" "$BIN" run "$SRC/tests/cases/dambreak_outputs_off.yaml" --quiet \
    --out "$work/run$1" --set time.max_steps="$1" \
    > /dev/null 2>&1 || { echo "alloc_per_step: the run of $1 steps failed" >&2; exit 1; }
  cat "$work"/count.* | sort -n | tail -1
}
a=$(count 60)
b=$(count 260)
per=$(/usr/bin/python3 -c "print(($b - $a) / 200)")
echo "alloc_per_step: $a mallocs for 60 steps, $b for 260: $per per step"
/usr/bin/python3 -c "import sys; sys.exit(0 if $per < 0.5 else 1)" || { echo "FAIL: more than 0.5 per step"; exit 1; }
