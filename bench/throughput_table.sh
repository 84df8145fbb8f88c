#!/usr/bin/env bash
# The throughput table of docs/performance.md, measured in one session with the
# variants interleaved round by round (the host is shared and noisy: medians
# of rounds, ratios within the session):
#   bench/throughput_table.sh [BUILD_DIR] [ROUNDS]
# Variants, all the 2D dam break at dx = 0.0520833 (230,400 particles):
#   unrefined, 1 thread, and the bare loop of the same column (ratio)
#   unrefined, 2 threads (no mpirun), and under mpirun -np 1 bound to 2 cores
#   the column split once (zone criterion over the whole column: 921,600)
#     by bench_throughput and by a run's run.json
#   the column split twice (max_level 2: 3,686,400), 1 thread
#   memory: max RSS / particles at 57,600 and 230,400 (the marginal cost)
# Not a test; takes about 6 minutes on 2 cores.
set -euo pipefail
BUILD=${1:-build}
ROUNDS=${2:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
bench="$BUILD/bench/bench_throughput"
splitsph="$BUILD/splitsph"
[[ -x "$bench" && -x "$splitsph" ]] || { echo "throughput_table: build first ($bench, $splitsph)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
DX=0.0520833
ZONE=(--set refinement.mode=dynamic --set refinement.criterion=zone
      --set "refinement.zones=[{lower: [-1,-1], upper: [26,26]}]")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rate() { grep -oE '[0-9.e+]+ particle-steps/s/rank' "$1" | head -1 | cut -d' ' -f1; }
for r in $(seq 1 "$ROUNDS"); do
  echo "round $r of $ROUNDS" >&2
  "$bench" --dx $DX --steps 40 --repeat 1 > "$tmp/u1.$r"
  "$bench" --dx $DX --steps 40 --repeat 1 --threads 2 --no-bare > "$tmp/u2.$r"
  mpirun -np 1 --map-by slot:PE=2 --bind-to core "$bench" --dx $DX --steps 40 --repeat 1 --threads 2 --no-bare \
    > "$tmp/um.$r"
  "$bench" --dx $DX --steps 30 --repeat 1 --no-bare "${ZONE[@]}" > "$tmp/s1.$r"
  rm -rf "$tmp/run"
  "$splitsph" run "$here/cases/dambreak.yaml" --quiet --out "$tmp/run" --set resolution.dx=$DX \
    --set output.snapshot_every=0 --set output.checkpoint_at_end=false --set time.max_steps=30 "${ZONE[@]}"
  grep -oE '"particle_steps_per_second": [0-9.e+]+' "$tmp/run/run.json" | cut -d' ' -f2 > "$tmp/sr.$r"
  "$bench" --dx $DX --steps 12 --repeat 1 --no-bare "${ZONE[@]}" --set refinement.max_level=2 > "$tmp/s2.$r"
done
"$bench" --dx 0.104167 --steps 10 --repeat 1 --no-bare > "$tmp/m57"
"$bench" --dx $DX --steps 10 --repeat 1 --no-bare > "$tmp/m230"
{
  for r in $(seq 1 "$ROUNDS"); do
    echo "u1 $(rate "$tmp/u1.$r") bare $(grep -oE 'bare loop: [0-9]+ particles  [0-9.e+]+' "$tmp/u1.$r" | awk '{print $5}')"
    echo "u2 $(rate "$tmp/u2.$r")"
    echo "um $(rate "$tmp/um.$r")"
    echo "s1 $(rate "$tmp/s1.$r")"
    echo "sr $(cat "$tmp/sr.$r")"
    echo "s2 $(rate "$tmp/s2.$r")"
  done
  for f in m57 m230; do
    echo "$f $(grep -oE '^particles [0-9]+' "$tmp/$f" | cut -d' ' -f2) $(grep -oE 'max RSS [0-9]+' "$tmp/$f" | cut -d' ' -f3)"
  done
} > "$tmp/raw"
/usr/bin/python3 - "$tmp/raw" <<'EOF'
import statistics as st, sys
v = {}
bare = []
mem = {}
for line in open(sys.argv[1]):
    f = line.split()
    if f[0] in ("m57", "m230"):
        mem[f[0]] = (int(f[1]), float(f[2]))
        continue
    v.setdefault(f[0], []).append(float(f[1]))
    if f[0] == "u1":
        bare.append(float(f[3]))
m = {k: st.median(x) for k, x in v.items()}
b = st.median(bare)
ratio_bare = st.median([u / c for u, c in zip(v["u1"], bare)])
print("| variant | particle-steps/s (median of %d) | ratio |" % len(bare))
print("| --- | --- | --- |")
print("| bare loop, unrefined column, 1 thread | %.3g | 1 |" % b)
print("| unrefined, 1 thread | %.3g | %.2f x bare loop |" % (m["u1"], ratio_bare))
print("| unrefined, 2 threads (no mpirun) | %.3g | %.2f x 1 thread |" % (m["u2"], m["u2"] / m["u1"]))
print("| unrefined, mpirun -np 1 --map-by slot:PE=2 --bind-to core, 2 threads | %.3g | %.2f x 1 thread |"
      % (m["um"], m["um"] / m["u1"]))
print("| split once (921,600), bench_throughput, 1 thread | %.3g | %.2f x unrefined |" % (m["s1"], m["s1"] / m["u1"]))
print("| split once, run.json of `splitsph run` (30 steps) | %.3g | %.2f x bench_throughput |" % (m["sr"], m["sr"] / m["s1"]))
print("| split twice (3,686,400), bench_throughput, 1 thread | %.3g | %.2f x unrefined |" % (m["s2"], m["s2"] / m["u1"]))
(n1, b1), (n2, b2) = mem["m57"], mem["m230"]
marg = (n2 * b2 - n1 * b1) / (n2 - n1)
print()
print("max RSS / particles: %.0f B at %d, %.0f B at %d; marginal %.0f B per particle, fixed %.1f MB"
      % (b1, n1, b2, n2, marg, (n2 * b2 - marg * n2) / 1e6))
EOF
