#!/bin/bash
# Checkpoints of the previous format_versions (4, and 3) still restart, to the
# bit, unverified (they carry no checksums) and with a warning saying so;
# older (or newer) ones are refused with exit 2 and a message naming the
# version found and the one expected.
#
#   bash tests/checkpoint_formats.sh SPLITSPH_BINARY SOURCE_DIR
#
# 1. the dynamic dam break on 2 ranks to step 300: checkpoint_000000.h5
#    (format_version 5);
# 2. copies made into what format_versions 4 and 3 wrote: the same datasets
#    and values without the checksums (attribute_checksums and each dataset's
#    checksum attribute); for 3, the four scalars renamed since back under
#    their old names (simulated_time/time, steps/step,
#    refinement_waves/waves, particles_moved_by_rebalance/particles_moved);
# 3. all three continued on 2 ranks to step 600: the final checkpoints
#    identical (tools/compare_snapshots.py: particle fields and every root
#    attribute but the wall-clock seconds); the old formats' runs print the
#    warning "written before checkpoints carried checksums", the new one not;
# 4. the format 3 copy marked format_version 2, and 6: exit 2, the message
#    names "format_version 2" (6) and "reads format_version 5".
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
TMP=$(mktemp -d "${TMPDIR:-/tmp}/checkpoint_formats.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
LIMIT=120
FAILED=0
pass() { echo "ok: $1"; }
fail() { echo "FAIL: $1${2:+: $2}"; FAILED=1; }

ARGS=(run "$SRC/cases/dambreak.yaml" --quiet --set refinement.mode=dynamic --set output.snapshot_every=0
      --set output.diagnostics_every=50)
timeout $LIMIT mpirun --oversubscribe -np 2 "$BIN" "${ARGS[@]}" --set time.max_steps=300 --out "$TMP/first" ||
  { echo "FAIL: first run exited $?"; exit 1; }
CK5=$TMP/first/checkpoints/checkpoint_000000.h5
[[ -f $CK5 ]] || { echo "FAIL: no $CK5"; exit 1; }

# set_version FILE VERSION [--rename]: format_version VERSION, the checksums
# removed; --rename: the scalars under their format_version 3 names.
set_version() {
  /usr/bin/python3 - "$@" <<'EOF'
import sys
import h5py
import numpy as np
path, version = sys.argv[1], int(sys.argv[2])
renamed = {"simulated_time": "time", "steps": "step", "refinement_waves": "waves",
           "particles_moved_by_rebalance": "particles_moved"}
with h5py.File(path, "r+") as f:
    if "attribute_checksums" in f.attrs:
        del f.attrs["attribute_checksums"]
    for d in f["particles"].values():
        if "checksum" in d.attrs:
            del d.attrs["checksum"]
    if "--rename" in sys.argv:
        for new, old in renamed.items():
            f.attrs[old] = f.attrs[new]
            del f.attrs[new]
    f.attrs["format_version"] = np.int32(version)
EOF
}
CK4=$TMP/format4.h5
CK3=$TMP/format3.h5
cp "$CK5" "$CK4" && set_version "$CK4" 4 || { echo "FAIL: cannot make a format 4 copy"; exit 1; }
cp "$CK5" "$CK3" && set_version "$CK3" 3 --rename || { echo "FAIL: cannot make a format 3 copy"; exit 1; }

for v in 5 4 3; do
  ck=$TMP/format$v.h5
  [[ $v == 5 ]] && ck=$CK5
  timeout $LIMIT mpirun --oversubscribe -np 2 "$BIN" "${ARGS[@]}" --set time.max_steps=600 --out "$TMP/from$v" \
    --restart "$ck" > "$TMP/from$v.log" 2>&1 || fail "restart from format_version $v" "exit $?: $(tail -2 "$TMP/from$v.log")"
  warned=0
  grep -q "format_version $v, written before checkpoints carried checksums" "$TMP/from$v.log" && warned=1
  if [[ $v == 5 && $warned == 1 ]]; then
    fail "format_version 5 restart" "warned of missing checksums"
  elif [[ $v != 5 && $warned == 0 ]]; then
    fail "format_version $v restart" "no warning of missing checksums: $(grep -m1 -i warning "$TMP/from$v.log")"
  fi
done
a=$TMP/from5/checkpoints/checkpoint_000001.h5
for v in 4 3; do
  b=$TMP/from$v/checkpoints/checkpoint_000001.h5
  if /usr/bin/python3 "$SRC/tools/compare_snapshots.py" "$a" "$b" --ignore-attrs refine_seconds rebalance_seconds \
      merge_seconds last_rebalance_seconds attribute_checksums > "$TMP/compare$v.log" 2>&1; then
    pass "a format_version $v checkpoint continues as its format_version 5 twin, to the bit (with the warning)"
  else
    fail "format $v restart" "$(tail -3 "$TMP/compare$v.log")"
  fi
done

for v in 2 6; do
  bad=$TMP/format$v.h5
  cp "$CK3" "$bad" && set_version "$bad" $v
  timeout $LIMIT mpirun --oversubscribe -np 2 "$BIN" "${ARGS[@]}" --out "$TMP/bad$v" --restart "$bad" \
    > "$TMP/bad$v.log" 2>&1
  rc=$?
  if [[ $rc -ne 2 ]]; then
    fail "format_version $v refused" "exit $rc (want 2)"
  elif ! grep -q "format_version $v written by splitsph .*reads format_version 5" "$TMP/bad$v.log"; then
    fail "format_version $v refused" "message: $(grep -m1 format_version "$TMP/bad$v.log")"
  else
    pass "format_version $v refused with exit 2: $(grep -m1 -o "format_version $v.*" "$TMP/bad$v.log")"
  fi
done
exit $FAILED
