#!/usr/bin/env bash
# The decomposition at cluster scale by dry run (`splitsph plan`): the dam
# break (cases/dambreak.yaml, cases/dambreak_3d.yaml) at about 10^6, 10^8 and
# 10^9 particles on 1,024, 4,096 and 16,384 ranks, one plan per cell, each
# bounded in time (timeout) and measured in memory (/usr/bin/time -v), and
# the Markdown table of docs/hpc.md ("Cluster scale by dry run").
#
#   bench/plan_table.sh [--scene tank|column] [--dims "2 3"] [--sizes "1e6 1e8 1e9"]
#                       [--ranks "1024 4096 16384"] [--timeout 3600] [--max-gb 14]
#                       [--build build] [--out out/plan_table] [--partitioner metis|hilbert]
#
# --scene tank: the cases as shipped (the column in its 150 m tank, six
# times as long, so most blocks are empty); column: the tank cut to the
# column (--set tank.upper), every block full. The spacing is set so that
# the column holds about N particles (2D: 25/dx = sqrt(N); 3D: the 25 x 10 x
# 25 m box, dx = (6250/N)^(1/3)). The second state is the plan's default
# splitting wave (the upper right quarter of the column, times 2^D).
# A cell whose METIS graph would not fit in --max-gb (its blocks x 130 B in
# 2D, 190 B in 3D: METIS's peak per block measured by the plan at 10^7
# particles) runs with --no-metis (the slab partition the run falls back to
# when METIS fails), and the table says so; a cell whose plan alone would
# not fit (blocks x (8 + 4 x 2^D + 4) B) is not run, and the table gives the
# figure. Each cell writes OUT/DIM_N_P.json (the plan) and .time (time -v).
# --partitioner hilbert: decomposition.partitioner=hilbert (mpi/sfc.hpp), no
# METIS graph (the curve's sort: 32 B per block on top of the plan's).
set -euo pipefail

scene=tank dims="2 3" sizes="1e6 1e8 1e9" ranks="1024 4096 16384" limit=3600 max_gb=14
build=build out=out/plan_table partitioner=metis
while [[ $# -gt 0 ]]; do
  case $1 in
    --scene) scene=$2; shift 2 ;;
    --dims) dims=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --timeout) limit=$2; shift 2 ;;
    --max-gb) max_gb=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --partitioner) partitioner=$2; shift 2 ;;
    *) echo "plan_table.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1}
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}

for dim in $dims; do
  case_file=$src/cases/dambreak.yaml
  [[ $dim == 3 ]] && case_file=$src/cases/dambreak_3d.yaml
  for n in $sizes; do
    # dx, the blocks the plan will build, and what to run: full, --no-metis or nothing.
    read -r dx mode blocks <<< "$(/usr/bin/python3 - "$dim" "$n" "$scene" "$max_gb" "$partitioner" <<'PY'
import math, sys
dim, n, scene, max_gb = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3], float(sys.argv[4])
hilbert = sys.argv[5] == "hilbert"
dx = 25 / round(math.sqrt(n)) if dim == 2 else (6250 / n) ** (1 / 3)
tank = ([25, 25] if dim == 2 else [25, 10, 25]) if scene == "column" else ([150, 60] if dim == 2 else [150, 10, 60])
side = 2 * 2 * 1.3 * dx  # block_cells (2) x the range 2 h, h = 1.3 dx
blocks = math.prod(max(1, math.ceil(L / side)) for L in tank)
plan = blocks * (8 + 4 * 2 ** dim + 4)
metis = blocks * (32 if hilbert else 130 if dim == 2 else 190)
fits_idx = hilbert or blocks * (2 * dim + 1) <= 2 ** 31 - 1
mode = "full" if plan + (metis if fits_idx else 0) <= max_gb * 1e9 else ("no-metis" if plan <= max_gb * 1e9 else "none")
print(f"{dx:.10g} {mode} {blocks}")
PY
)"
    for p in $ranks; do
      name=${dim}d_${n}_${p}
      sets=(--set "resolution.dx=$dx" --set "decomposition.partitioner=$partitioner")
      if [[ $scene == column ]]; then
        if [[ $dim == 2 ]]; then sets+=(--set "tank.upper=[25,25]"); else sets+=(--set "tank.upper=[25,10,25]"); fi
      fi
      extra=()
      [[ $mode == no-metis ]] && extra=(--no-metis)
      if [[ $mode == none ]]; then
        echo "{\"skipped\": true, \"blocks\": $blocks, \"dimension\": $dim, \"ranks\": $p, \"size\": \"$n\"}" > "$out/$name.json"
        echo "$name: not run ($blocks blocks)"
        continue
      fi
      echo "$name: dx $dx, $blocks blocks, $mode"
      if ! timeout "$limit" /usr/bin/time -v -o "$out/$name.time" "$build/splitsph" plan "$case_file" --ranks "$p" \
          "${sets[@]}" "${extra[@]}" --json > "$out/$name.json" 2> "$out/$name.err"; then
        echo "{\"failed\": true, \"blocks\": $blocks, \"dimension\": $dim, \"ranks\": $p, \"size\": \"$n\"}" > "$out/$name.json"
        echo "$name: failed or timed out (${limit} s)"
      fi
    done
  done
done

/usr/bin/python3 - "$out" "$scene" <<'PY'
import glob, json, os, re, sys
out, scene = sys.argv[1], sys.argv[2]
rows = []
for f in sorted(glob.glob(os.path.join(out, "*.json"))):
    j = json.load(open(f))
    t = f[:-5] + ".time"
    rss = wall = None
    if os.path.exists(t):
        s = open(t).read()
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", s)
        rss = int(m.group(1)) * 1024 if m else None
        m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", s)
        if m:
            parts = [float(x) for x in m.group(1).split(":")]
            wall = sum(v * 60 ** i for i, v in enumerate(reversed(parts)))
    rows.append((j, rss, wall))
rows.sort(key=lambda r: (r[0].get("dimension", 0), float(r[0].get("size", r[0].get("particles", 0)) if "size" in r[0] else r[0].get("particles", 0)), r[0].get("ranks", 0)))
print(f"\n{scene}: | dim | particles | ranks | blocks | partition | partition s | imbalance | empty ranks | halo / owned (cube) | every rank MB | rank 0 MB | wave: imbalance -> after | moved | plan s, GB |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for j, rss, wall in rows:
    if j.get("skipped") or j.get("failed"):
        what = "not run" if j.get("skipped") else "failed"
        print(f"| {j['dimension']}D | {j['size']} | {j['ranks']} | {j['blocks']:.3g} | {what} | | | | | | | | | |")
        continue
    s = j["second_state"]
    part = j["partitioner"] if j["partitioner"] != "slab" else f"slab ({j['metis_not_used']})"
    if s["adopted"]:
        after = f"{s['imbalance_before']:.3f} -> {s['imbalance_after']:.3f}"
    elif s["rebalanced"]:
        after = f"{s['imbalance_before']:.3f}, kept ({s['metis_not_used'] or 'no better'})"
    else:
        after = f"{s['imbalance_before']:.3f}, under the trigger"
    print(f"| {j['dimension']}D | {j['particles']:.4g} | {j['ranks']} | {j['blocks']:.3g} | {part} | {j['partition_seconds']:.3g} "
          f"| {j['imbalance']:.3f} | {j['empty_ranks']} | {j['halo_per_owned']:.3f} ({j['halo_cube_bound']:.3f}) "
          f"| {j['decomposition_bytes_per_rank'] / 1e6:.4g} | {j['decomposition_bytes_rank0'] / 1e6:.4g} | {after} "
          f"| {100 * j['moved_fraction']:.1f}% | {wall or 0:.0f}, {(rss or 0) / 1e9:.2f} |")
PY
