#!/bin/bash
# `splitsph plan` at the command line (app/plan_cmd.hpp; its agreement with a
# real run is tests/test_plan.cpp): --json prints one object with the keys
# the docs promise; --replicate K multiplies the particles by K exactly, from
# a case and from a snapshot, and tiles the tank on the grid closest to a
# cube; the plan of a run's t = 0 snapshot is the plan of its case;
# --cores-per-node lists every ranks-per-node x threads choice; bad input
# exits 2 with a message naming the file, the key or the option.
#
#   bash tests/plan_cli.sh SPLITSPH_BINARY SOURCE_DIR
#
# Prints one line per check and 'N passed, M failed'; exits 1 on any failure.
set -u

if [[ $# -ne 2 ]]; then
  echo "usage: $0 SPLITSPH_BINARY SOURCE_DIR" >&2
  exit 2
fi
BIN=$1
SRC=$2
PY=/usr/bin/python3
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}

TMP=$(mktemp -d "${TMPDIR:-/tmp}/plan_cli.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
LIMIT=120

passed=0
failed=0
pass() { passed=$((passed + 1)); echo "ok    $1"; }
fail() {
  failed=$((failed + 1))
  echo "FAIL  $1: $2"
  if [[ -s $TMP/stderr ]]; then sed -n '1,6s/^/        stderr: /p' "$TMP/stderr"; fi
}
CASE=$SRC/cases/dambreak.yaml

# json NAME PYTHON_CHECK ARGS...: runs the plan with --json; the check sees
# the object as `j` (and the other plans stored by earlier calls as plans[NAME]).
json() {
  local name=$1 check=$2
  shift 2
  if ! timeout "$LIMIT" "$BIN" plan "$@" --json > "$TMP/$name.json" 2> "$TMP/stderr"; then
    fail "$name" "exit status $?"
    return
  fi
  if msg=$($PY - "$TMP" "$name" "$check" <<'PY' 2>&1
import json, sys, os
tmp, name, check = sys.argv[1:]
text = open(os.path.join(tmp, name + ".json")).read()
j = json.loads(text)
assert text.count("\n") == 1, "not one line"
plans = {f[:-5]: json.load(open(os.path.join(tmp, f))) for f in os.listdir(tmp) if f.endswith(".json")}
exec(check)
PY
  ); then pass "$name"; else fail "$name" "$msg"; fi
}

# --- one JSON object with the keys
json keys '
need = ["particles", "ranks", "imbalance", "halo_per_owned", "decomposition_bytes_per_rank",
        "partition_seconds", "moved_fraction", "blocks_per_rank", "particles_per_rank", "second_state"]
missing = [k for k in need if k not in j]
assert not missing, missing
assert j["particles"] == 900 and j["ranks"] == 8, (j["particles"], j["ranks"])
assert j["particles_per_rank"]["mean"] == 900 / 8
assert j["imbalance"] >= 1 and j["halo_per_owned"] > 0 and j["decomposition_bytes_per_rank"] > 0
assert 0 < j["moved_fraction"] < 1 and j["second_state"]["adopted"]
' "$CASE" --ranks 8

# --- --replicate: K times the particles, exactly; the grid of copies
json replicate6 '
assert j["particles"] == 6 * plans["keys"]["particles"], j["particles"]
assert j["replicate"] == [2, 3], j["replicate"]  # 300 x 180 m: the closest to a square
assert j["blocks"] == 6 * plans["keys"]["blocks"], (j["blocks"], plans["keys"]["blocks"])
' "$CASE" --ranks 8 --replicate 6
json replicate_axes '
assert j["particles"] == 12 * 900 and j["replicate"] == [4, 3], (j["particles"], j["replicate"])
' "$CASE" --ranks 8 --replicate 4x3

# --- from a snapshot: the t = 0 snapshot of the case is the case's scene
if timeout "$LIMIT" "$BIN" run "$CASE" --quiet --out "$TMP/run" --set time.max_steps=1 \
    > "$TMP/stdout" 2> "$TMP/stderr"; then
  SNAP=$TMP/run/snapshots/snapshot_000000.h5
  json snapshot '
k = plans["keys"]
for key in ["particles", "imbalance", "halo_per_owned", "particles_per_rank", "blocks_per_rank"]:
    assert j[key] == k[key], (key, j[key], k[key])
' "$CASE" --ranks 8 --from "$SNAP"
  json snapshot_replicate7 '
assert j["particles"] == 7 * 900, j["particles"]
' "$CASE" --ranks 8 --from "$SNAP" --replicate 7
  json snapshot_then '
s = j["second_state"]
assert s["particles"] == 900 and s["source"].endswith("snapshot_000001.h5"), s
' "$CASE" --ranks 8 --from "$SNAP" --then "$TMP/run/snapshots/snapshot_000001.h5"
else
  fail "snapshot" "the run for the snapshot failed (exit $?)"
fi

# --- the hybrid table: every divisor of the node's cores
json hybrid '
h = j["hybrid"]
assert h["nodes"] == 2 and h["cores_per_node"] == 4, h
assert [(c["ranks_per_node"], c["threads_per_rank"], c["ranks"]) for c in h["choices"]] == \
    [(4, 1, 8), (2, 2, 4), (1, 4, 2)], h["choices"]
assert all(c["halo_per_node"]["mean"] >= c["internode_halo_per_node"]["mean"] for c in h["choices"])
' "$CASE" --ranks 8 --cores-per-node 4

# --- bad input: exit 2, a message naming what is wrong
# bad NAME TEXT ARGS...: expects exit 2 and TEXT in the message.
bad() {
  local name=$1 text=$2 rc
  shift 2
  timeout "$LIMIT" "$BIN" plan "$@" > "$TMP/stdout" 2> "$TMP/stderr"
  rc=$?
  if [[ $rc -ne 2 ]]; then fail "bad_$name" "exit status $rc, expected 2"; return; fi
  if ! grep -qF -- "$text" "$TMP/stderr"; then fail "bad_$name" "stderr does not say '$text'"; return; fi
  pass "bad_$name (exit 2: $(head -c 150 "$TMP/stderr" | head -n 1))"
}
printf 'name: x\ndimension: 2\ncolour: blue\n' > "$TMP/bad.yaml"
echo "not HDF5" > "$TMP/junk.h5"
$PY -c "
import h5py, numpy as np
with h5py.File('$TMP/three_d.h5', 'w') as f:
    f.attrs['dimension'] = np.int32(3)
    f.create_dataset('particles/position', data=np.zeros((4, 3)))
"
bad no_case "nope.yaml" "$TMP/nope.yaml" --ranks 4
bad case_key "bad.yaml" "$TMP/bad.yaml" --ranks 4
bad set_key "resolution.dx" "$CASE" --ranks 4 --set resolution.dx=-1
bad ranks_zero "--ranks" "$CASE" --ranks 0
bad no_ranks "--ranks" "$CASE"
bad snapshot_missing "missing.h5" "$CASE" --ranks 4 --from "$TMP/missing.h5"
bad snapshot_junk "junk.h5" "$CASE" --ranks 4 --from "$TMP/junk.h5"
bad snapshot_dimension "three_d.h5" "$CASE" --ranks 4 --from "$TMP/three_d.h5"
bad then_alone "--then" "$CASE" --ranks 4 --then "$TMP/junk.h5"
bad replicate_word "--replicate" "$CASE" --ranks 4 --replicate many
bad replicate_axes "--replicate" "$CASE" --ranks 4 --replicate 2x2x2
bad wave_box "--wave-box" "$CASE" --ranks 4 --wave-box 0,0,1
bad wave_box_order "--wave-box" "$CASE" --ranks 4 --wave-box 5,5,1,1
bad nodes_alone "--nodes" "$CASE" --ranks 4 --nodes 2

echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
