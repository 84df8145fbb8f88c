#!/bin/bash
# A checkpoint damaged after it was written is refused, never continued from:
# the checksums (io/checksum.hpp) and the check of the state
# (src/state_check.hpp) at a restart, and --restart latest's fallback to the
# newest checkpoint that passes (docs/hpc.md, "Checkpoints and restart").
#
#   bash tests/checkpoint_damage.sh SPLITSPH_BINARY SOURCE_DIR
#
# The scene: tests/cases/dambreak_checkpoints.yaml (900 particles, a
# checkpoint every 0.2 s) to step 300: checkpoints 0 (t = 0), 1 (t = 0.2) and
# 2 (the end).
# 1. Rank counts: run on 1 and on 3 ranks; the final checkpoints' dataset
#    checksums are identical (rows in another order, ranks_written differs),
#    tools/checkpoint_checksum.py (numpy, a second implementation) agrees
#    with every one, and each continues on another rank count (3 -> 1,
#    1 -> 2) with exit 0.
# 2. Damage (the issue's experiment, a fixed seed): 20 copies of the 1-rank
#    checkpoint 2, each with 1-64 bytes XORed with a non-zero byte: 12 at
#    random offsets inside the datasets' data, 2 inside the parameters text,
#    1 inside a scalar's value, 1 inside the attribute list's text, 1 inside
#    an attribute's name, 1 inside the 8 bytes of a dataset's data address
#    (its layout message), 2 anywhere in the file. Each restart (on 1 and 2
#    ranks in turn) must exit 2 with a message naming the file, and never 0;
#    the data copies must name their dataset ("fails its checksum").
# 3. Fallback: the 2-rank run's newest checkpoint damaged; --restart latest
#    exits 0, says on stderr which file it refused and why and which one it
#    continues from, and ends bitwise identical (the final checkpoint, and
#    diagnostics.csv byte for byte) to a restart from that checkpoint named
#    explicitly; all three damaged: exit 2 with the list of the three.
# 4. The physical state: copies of checkpoint 2 with a NaN position, a
#    negative smoothing length, a level out of range, row 100's id that of
#    row 50, sealed again (checkpoint_checksum.py seal: the checksums right,
#    the values not), and the NaN one as a format_version 4 file (no
#    checksums): exit 2 naming the particle's id, the field and the value
#    (the two rows and the id).
# Prints one line per check; exits 1 on any failure.
set -u
if [[ $# -ne 2 ]]; then
  echo "usage: $0 SPLITSPH_BINARY SOURCE_DIR" >&2
  exit 2
fi
BIN=$1
SRC=$2
[[ -x $BIN ]] || { echo "$0: $BIN: not an executable" >&2; exit 2; }
CASE=$SRC/tests/cases/dambreak_checkpoints.yaml
TOOL=$SRC/tools/checkpoint_checksum.py
PY=/usr/bin/python3
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/checkpoint_damage.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
LIMIT=120
FAILED=0
pass() { echo "ok: $1"; }
fail() { echo "FAIL: $1${2:+: $2}"; FAILED=1; }
run() {  # NP OUT LOG ARGS...: splitsph run of the case (NP 0: one rank without mpirun); its exit status
  local np=$1 out=$2 log=$3
  shift 3
  local launch=(mpirun --oversubscribe -np "$np")
  [[ $np == 0 ]] && launch=()
  timeout $LIMIT "${launch[@]}" "$BIN" run "$CASE" --quiet --out "$out" "$@" > "$log" 2>&1 < /dev/null
}

# --- 1. rank counts -------------------------------------------------------------
run 1 "$TMP/np1" "$TMP/np1.log" --set time.max_steps=300 || { echo "FAIL: 1-rank run: $(tail -3 "$TMP/np1.log")"; exit 1; }
run 3 "$TMP/np3" "$TMP/np3.log" --set time.max_steps=300 || { echo "FAIL: 3-rank run: $(tail -3 "$TMP/np3.log")"; exit 1; }
CK=$TMP/np1/checkpoints/checkpoint_000002.h5
CK3=$TMP/np3/checkpoints/checkpoint_000002.h5
if msg=$($PY - "$CK" "$CK3" <<'EOF'
import sys
import h5py
import numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
assert a.attrs["ranks_written"] == 1 and b.attrs["ranks_written"] == 3, "ranks_written"
ia, ib = a["particles/id"][...], b["particles/id"][...]
assert not np.array_equal(ia, ib) and np.array_equal(np.sort(ia), np.sort(ib)), "the rows are not reordered"
for name in a["particles"]:
    ca, cb = a["particles"][name].attrs["checksum"], b["particles"][name].attrs["checksum"]
    assert ca == cb, f"{name}: 0x{int(ca):016x} on 1 rank, 0x{int(cb):016x} on 3"
print(f"{len(a['particles'])} datasets")
EOF
); then
  pass "checksums identical written on 1 and 3 ranks (rows in another order): $msg"
else
  fail "checksums across rank counts" "$msg"
fi
if $PY "$TOOL" verify "$CK" "$CK3" > "$TMP/tool.log" 2>&1; then
  pass "checkpoint_checksum.py verifies both (a second implementation agrees)"
else
  fail "checkpoint_checksum.py verify" "$(head -3 "$TMP/tool.log")"
fi
if run 1 "$TMP/from3" "$TMP/from3.log" --set time.max_steps=320 --restart "$CK3" &&
   run 2 "$TMP/from1" "$TMP/from1.log" --set time.max_steps=320 --restart "$CK"; then
  pass "the 3-rank checkpoint verified and continued on 1 rank, the 1-rank one on 2"
else
  fail "restart on another rank count" "$(tail -2 "$TMP/from3.log" "$TMP/from1.log")"
fi

# --- 2. damage ------------------------------------------------------------------
# damage.py SOURCE DEST_DIR: writes DEST_DIR/NN_kind.h5 and prints one line per copy.
$PY - "$CK" "$TMP/damaged" > "$TMP/copies.txt" <<'EOF'
import os
import random
import sys
import h5py
import numpy as np
src, out = sys.argv[1], sys.argv[2]
os.makedirs(out)
data = open(src, "rb").read()
rng = random.Random(20240527)
with h5py.File(src, "r") as f:
    spans = {name: (d.id.get_offset(), d.id.get_storage_size()) for name, d in f["particles"].items()}
    params = bytes(f.attrs["parameters"])
    dt = np.float64(f.attrs["dt"]).tobytes()
    listing = bytes(f.attrs["attribute_checksums"])
def region(needle):
    at = data.find(needle)
    assert at >= 0 and data.find(needle, at + 1) < 0, f"{needle[:20]!r} not found once"
    return at, len(needle)
copies = []
for k in range(12):
    name = rng.choice(sorted(spans))
    copies.append((f"data_{name}", [spans[name]]))
copies += [("parameters", [region(params)])] * 2
copies += [("scalar_dt", [region(dt)]), ("attribute_list", [region(listing)])]
copies += [("attribute_name", [region(b"particles_split\x00")])]
copies += [("address_position", [region(int(spans["position"][0]).to_bytes(8, "little"))])]
copies += [("anywhere", [(0, len(data))])] * 2
for i, (kind, where) in enumerate(copies):
    b = bytearray(data)
    at, size = where[0]
    n = rng.randint(1, min(64, size))
    for _ in range(n):
        b[at + rng.randrange(size)] ^= rng.randint(1, 255)
    path = os.path.join(out, f"{i:02d}_{kind}.h5")
    open(path, "wb").write(bytes(b))
    print(path, kind, n)
EOF
[[ -s $TMP/copies.txt ]] || { echo "FAIL: no damaged copies"; exit 1; }
refused=0
np=2
while read -r copy kind n; do
  log=${copy%.h5}.log
  np=$((2 - np))  # 1 rank (without mpirun, which takes a second to start) and 2 ranks in turn
  run $np "$TMP/out_$(basename "${copy%.h5}")" "$log" --set time.max_steps=320 --restart "$copy"
  rc=$?
  first=$(grep -m1 "error" "$log" | cut -c1-200)
  if [[ $rc -ne 2 ]]; then
    fail "$(basename "$copy") ($n bytes) refused" "exit $rc (want 2): $first"
  elif ! grep -q "$copy" "$log"; then
    fail "$(basename "$copy") refused" "the message does not name the file: $first"
  elif [[ $kind == data_* ]] && ! grep -q "dataset '/particles/${kind#data_}' fails its checksum" "$log"; then
    fail "$(basename "$copy") refused" "not by its dataset's checksum: $first"
  else
    refused=$((refused + 1))
  fi
done < "$TMP/copies.txt"
total=$(wc -l < "$TMP/copies.txt")
if [[ $refused -eq $total && $total -eq 20 ]]; then
  pass "all $total damaged copies refused with exit 2, none continued"
else
  fail "damaged copies" "$refused of $total refused as they should be"
fi

# --- 3. --restart latest falls back -----------------------------------------------
run 2 "$TMP/chain" "$TMP/chain.log" --set time.max_steps=300 || fail "2-rank run" "$(tail -2 "$TMP/chain.log")"
cp -r "$TMP/chain" "$TMP/named"
rm "$TMP/named/checkpoints/checkpoint_000002.h5"
NEWEST=$TMP/chain/checkpoints/checkpoint_000002.h5
PREVIOUS=$TMP/chain/checkpoints/checkpoint_000001.h5
$PY - "$NEWEST" <<'EOF'
import sys
import h5py
with h5py.File(sys.argv[1], "r") as f:
    at = f["particles/velocity"].id.get_offset()
with open(sys.argv[1], "r+b") as f:
    f.seek(at + 1000)
    b = f.read(1)
    f.seek(at + 1000)
    f.write(bytes([b[0] ^ 0x40]))
EOF
run 2 "$TMP/chain" "$TMP/latest.log" --set time.max_steps=600 --restart latest
rc=$?
run 2 "$TMP/named" "$TMP/named.log" --set time.max_steps=600 --restart "$TMP/named/checkpoints/checkpoint_000001.h5" ||
  fail "restart from checkpoint 1 named" "$(tail -2 "$TMP/named.log")"
if [[ $rc -ne 0 ]]; then
  fail "--restart latest past a damaged newest checkpoint" "exit $rc: $(grep -m1 error "$TMP/latest.log")"
elif ! grep -q "refused: .*$NEWEST.*dataset '/particles/velocity' fails its checksum" "$TMP/latest.log"; then
  fail "--restart latest names the refused file and why" "$(grep -m2 warning "$TMP/latest.log")"
elif ! grep -q "continuing from '$PREVIOUS', the newest checkpoint that passes its checks (1 newer refused)" \
    "$TMP/latest.log"; then
  fail "--restart latest names the checkpoint used" "$(grep -m2 warning "$TMP/latest.log")"
else
  pass "--restart latest refused checkpoint 2 and continued from checkpoint 1, saying so"
fi
last=$(ls "$TMP/named/checkpoints" | tail -1)
if $PY "$SRC/tools/compare_snapshots.py" "$TMP/chain/checkpoints/$last" "$TMP/named/checkpoints/$last" \
    --ignore-attrs attribute_checksums refine_seconds rebalance_seconds merge_seconds last_rebalance_seconds \
    > "$TMP/compare.log" 2>&1 && cmp -s "$TMP/chain/diagnostics.csv" "$TMP/named/diagnostics.csv"; then
  pass "the fallback ends bitwise identical to a restart from checkpoint 1 ($last, diagnostics.csv)"
else
  fail "fallback identical to the named restart" "$(tail -2 "$TMP/compare.log")"
fi
mkdir -p "$TMP/none/checkpoints"
for k in 0 1 2; do
  head -c 5000 "$CK" > "$TMP/none/checkpoints/checkpoint_00000$k.h5"  # truncated
done
run 2 "$TMP/none" "$TMP/none.log" --restart latest
rc=$?
if [[ $rc -eq 2 ]] && grep -q "none of its 3 checkpoints passes its checks" "$TMP/none.log" &&
   [[ $(grep -c "^  .*checkpoint_00000[012].h5': truncated file" "$TMP/none.log") -eq 3 ]]; then
  pass "no good checkpoint: exit 2 with the list of the 3 refused"
else
  fail "no good checkpoint" "exit $rc: $(grep -m1 -A3 error "$TMP/none.log")"
fi

# --- 4. the physical state ----------------------------------------------------------
# bad.py SOURCE DEST WHAT [--format4]: DEST a copy of SOURCE with one unphysical value
# in row 100, sealed again (or, with --format4, without checksums); prints the id.
bad() {
  $PY - "$@" <<'EOF'
import shutil
import subprocess
import sys
import h5py
import numpy as np
src, dst, what = sys.argv[1:4]
shutil.copy(src, dst)
with h5py.File(dst, "r+") as f:
    g = f["particles"]
    if what == "nan_position":
        g["position"][100, 1] = np.nan
    elif what == "negative_h":
        g["smoothing_length"][100] = -g["smoothing_length"][100]
    elif what == "level":
        g["level"][100] = 9
    elif what == "duplicate_id":
        g["id"][100] = g["id"][50]
    print(int(g["id"][100]))
    if "--format4" in sys.argv:
        del f.attrs["attribute_checksums"]
        for d in g.values():
            del d.attrs["checksum"]
        f.attrs["format_version"] = np.int32(4)
if "--format4" not in sys.argv:
    subprocess.run([sys.executable, sys.argv[-1], "seal", dst], check=True)
EOF
}
for what in nan_position negative_h level duplicate_id nan_position_format4; do
  copy=$TMP/$what.h5
  if [[ $what == *_format4 ]]; then
    id=$(bad "$CK" "$copy" "${what%_format4}" --format4)
  else
    id=$(bad "$CK" "$copy" "$what" "$TOOL")
  fi
  case $what in
    nan_position*) want="particle $id (row 100 of the file) has position_y = nan, which is not finite" ;;
    negative_h) want="particle $id (row 100 of the file) has smoothing_length = -[0-9.e+-]*, which is not finite and positive" ;;
    level) want="particle $id (row 100 of the file) has level = 9, which is deeper than the case's deepest level 0" ;;
    duplicate_id) want="the particles in rows 50 and 100 of the file have the same id $id" ;;
  esac
  run 2 "$TMP/out_$what" "$TMP/$what.log" --restart "$copy"
  rc=$?
  if [[ $rc -eq 2 ]] && grep -q "checkpoint '$copy': unphysical state: $want" "$TMP/$what.log"; then
    pass "$what: exit 2: $(grep -o "unphysical state: .*" "$TMP/$what.log")"
  else
    fail "$what refused" "exit $rc: $(grep -m1 error "$TMP/$what.log")"
  fi
done
if grep -q "format_version 4, written before checkpoints carried checksums" "$TMP/nan_position_format4.log"; then
  pass "the format_version 4 copy was read with the warning"
else
  fail "format_version 4 warning" "$(grep -m1 warning "$TMP/nan_position_format4.log")"
fi
exit $FAILED
