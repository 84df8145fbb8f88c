#!/bin/bash
# Threads and core binding (docs/hpc.md, "Threads and binding"): a rank bound to
# fewer cores than its --threads gets one warning on stderr naming the fix;
# scripts/mpirun.sh with --threads 2 does not bind, so no warning there; a
# plain run without mpirun is not warned either.
#
#   bash tests/threads_binding.sh SPLITSPH_BINARY SOURCE_DIR
#
# Needs at least 2 cores (CI has 2); with fewer it reports a skip and passes.
set -u
BIN=$1
SRC=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if [[ $(nproc) -lt 2 ]]; then
  echo "threads_binding: fewer than 2 cores here: skipped"
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(run "$SRC/cases/dambreak.yaml" --quiet --threads 2 --set time.max_steps=3 --set output.snapshot_every=0)
fail=0
check() {  # name, expect (warn|quiet), stderr file
  if grep -q "threads share cores" "$3"; then got=warn; else got=quiet; fi
  if [[ $got == "$2" ]]; then
    echo "ok: $1 ($got)"
  else
    echo "FAIL: $1: expected $2, got $got"
    cat "$3"
    fail=1
  fi
}
mpirun -np 1 --bind-to core "$BIN" "${args[@]}" --out "$work/a" 2> "$work/a.err"
check "mpirun -np 1 --bind-to core, 2 threads" warn "$work/a.err"
grep -q -- "--map-by slot:PE=2 --bind-to core" "$work/a.err" || { echo "FAIL: the warning names no fix"; fail=1; }
bash "$SRC/scripts/mpirun.sh" -np 1 "$BIN" "${args[@]}" --out "$work/b" 2> "$work/b.err"
check "scripts/mpirun.sh -np 1, 2 threads" quiet "$work/b.err"
"$BIN" "${args[@]}" --out "$work/c" 2> "$work/c.err"
check "no mpirun, 2 threads" quiet "$work/c.err"
exit $fail
