#!/usr/bin/env bash
# Weak or strong scaling series of `splitsph run`, with refinement on, off or
# both, written as a CSV and plotted (tools/plot_scaling.py).
#
#   bench/scaling.sh --mode weak|strong [--dimension 2|3] [--ranks "1 2"]
#                    [--refine on|off|both] [--dx 0.0520833 (2D) | 0.3125 (3D)] [--steps 30]
#                    [--threads 1] [--repeat 3] [--out out/scaling] [--build build]
#                    [--launcher "scripts/mpirun.sh -np {np}"]
#
# The problem is the dam break (2D: cases/dambreak.yaml; 3D:
# cases/dambreak_3d.yaml, the column 10 m across a free-slip channel):
#   strong - the same problem on every rank count: the 25 m column at
#            spacing dx (2D dx 0.0520833: 230,400 particles; 3D dx 0.3125:
#            80 x 32 x 80 = 204,800), in the 150 m tank;
#   weak   - the problem grows with the ranks P: a column 25 P m wide in a
#            tank 150 P m long, so every rank holds about one column's
#            particles (230,400 in 2D, 204,800 in 3D at the default dx).
# Refinement "on" is the dynamic refinement of bench/strong_scaling.sh: a
# zone criterion over the upper right quarter of the (first) column splits
# it in the first wave (57,600 parents -> +172,800 particles at dx
# 0.0520833), then the rebalancer moves the load; in the weak series every
# column's quarter (P zones).
# Each run is `steps` steps with no output but run.json (time.max_steps; the
# phases are timed by the run itself, max over ranks). Time per step =
# the sum of run.json's phase_seconds / steps (the set-up and the final
# checkpoint are left out); every run is repeated --repeat times, the
# repeats interleaved (all rank counts, then again), and the CSV gives the
# median (the phase shares of the median run). Efficiency: strong
# T(1) / (P T(P)), weak T(1) / T(P), against the smallest rank count of the
# series.
# {np} in --launcher is replaced by the rank count: on a cluster, e.g.
#   --launcher "srun -n {np} --cpu-bind=cores"  (jobscripts/slurm_scaling.sh)
#   --launcher "mpirun -np {np} --bind-to core" (jobscripts/pbs_scaling.sh)
# Writes OUT/scaling_MODE.csv and OUT/scaling_MODE.png; timings only mean
# something up to the cores there are (docs/hpc.md, "Scaling studies").
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
mode="" dim=2 ranks="1 2" refine=both dx="" steps=30 threads=1 repeat=3
out="$here/out/scaling" build="$here/build" launcher="$here/scripts/mpirun.sh -np {np}"
usage() { sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --mode) mode=$2; shift 2 ;;
    --dimension) dim=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --refine) refine=$2; shift 2 ;;
    --dx) dx=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --launcher) launcher=$2; shift 2 ;;
    -h | --help) usage ;;
    *) echo "scaling.sh: unknown option '$1'" >&2; usage ;;
  esac
done
case "$mode" in weak | strong) ;; *) echo "scaling.sh: --mode weak|strong is required" >&2; usage ;; esac
case "$refine" in on | off | both) ;; *) echo "scaling.sh: --refine on|off|both, not '$refine'" >&2; exit 2 ;; esac
case "$dim" in
  2) case_file="$here/cases/dambreak.yaml" dx=${dx:-0.0520833} ;;
  3) case_file="$here/cases/dambreak_3d.yaml" dx=${dx:-0.3125} ;;
  *) echo "scaling.sh: --dimension 2|3, not '$dim'" >&2; exit 2 ;;
esac
for p in $ranks $repeat $steps; do
  [[ "$p" =~ ^[1-9][0-9]*$ ]] || { echo "scaling.sh: --ranks, --repeat, --steps: '$p' is not a positive integer" >&2; exit 2; }
done
bin="$build/splitsph"
[ -x "$bin" ] || { echo "scaling.sh: $bin: missing (build it: cmake --preset release && ninja -C build)" >&2; exit 2; }
mkdir -p "$out"
csv="$out/scaling_$mode.csv"
refines=$([ "$refine" = both ] && echo "off on" || echo "$refine")
export OMP_NUM_THREADS=$threads
runs=()
for ((r = 1; r <= repeat; r++)); do
  for rf in $refines; do
    for p in $ranks; do
      sets=(--set "resolution.dx=$dx" --set "time.max_steps=$steps" --set output.snapshot_every=0
            --set output.diagnostics_every=1000000 --set output.checkpoint_at_end=false
            --set output.probes.surge_front.enabled=false)
      scale=1
      if [ "$mode" = weak ]; then
        scale=$p
        if [ "$dim" = 2 ]; then
          sets+=(--set "tank.upper=[$((150 * p)), 60]" --set "blocks.0.upper=[$((25 * p)), 25]")
        else
          sets+=(--set "tank.upper=[$((150 * p)), 10, 60]" --set "blocks.0.upper=[$((25 * p)), 10, 25]")
        fi
      fi
      if [ "$rf" = on ]; then
        zones=""
        for ((c = 0; c < scale; c++)); do
          if [ "$dim" = 2 ]; then
            zones+="${zones:+, }{lower: [$((25 * c + 12)).5, 12.5], upper: [$((25 * c + 25)), 25]}"
          else
            zones+="${zones:+, }{lower: [$((25 * c + 12)).5, 0, 12.5], upper: [$((25 * c + 25)), 10, 25]}"
          fi
        done
        sets+=(--set refinement.mode=dynamic --set refinement.criterion=zone --set "refinement.zones=[$zones]")
      fi
      dir="$out/${mode}_refine-${rf}_np${p}_r$r"
      rm -rf "$dir"
      cmd=(${launcher//\{np\}/$p} "$bin" run "$case_file" --quiet --threads "$threads" --out "$dir"
           "${sets[@]}")
      echo "scaling.sh: [repeat $r] ${cmd[*]}" >&2
      "${cmd[@]}" >"$dir.log" 2>&1 || { echo "scaling.sh: the run on $p rank(s) failed: see $dir.log" >&2; exit 1; }
      runs+=("$rf:$p:$dir/run.json")
    done
  done
done
/usr/bin/python3 - "$csv" "$mode" "$dim" "$threads" "${runs[@]}" <<'PY'
import json, statistics, sys
csv, mode, dim, threads = sys.argv[1:5]
by = {}
for item in sys.argv[5:]:
    rf, p, path = item.split(":", 2)
    r = json.load(open(path))
    ph = r["phase_seconds"]
    by.setdefault((rf, int(p)), []).append((sum(ph.values()) / r["steps"], r))
phases = ("pair_loops", "neighbour_search", "halo_and_ghosts", "migration", "rebalance", "refine", "integration",
          "output")
lines = ["mode,dimension,refine,ranks,threads,repeats,particles_start,particles_end,steps,seconds_per_step,"
         "seconds_per_step_min,seconds_per_step_max,efficiency,wall_seconds,"
         "pair_loops,neighbour_search,halo_and_ghosts,migration,rebalance,refine_phase,integration,output"]
for rf in dict.fromkeys(k[0] for k in by):
    ps = sorted(p for (f, p) in by if f == rf)
    base = None
    for p in ps:
        runs = sorted(by[(rf, p)], key=lambda x: x[0])
        t, r = runs[len(runs) // 2]  # the median run (the lower middle one for an even count)
        t = statistics.median(x[0] for x in runs)
        if base is None:
            base = (t, p)
        eff = base[0] * base[1] / (p * t) if mode == "strong" else base[0] / t
        ph = r["phase_seconds"]
        tot = sum(ph.values())
        k = 2 ** int(dim) - 1  # particles added by one split
        start = r["final_particles"] - k * (r.get("particles_split", 0) - r.get("particles_merged", 0))
        lines.append(",".join([mode, dim, rf, str(p), threads, str(len(runs)), str(start), str(r["final_particles"]),
                               str(r["steps"]), f"{t:.6g}", f"{runs[0][0]:.6g}", f"{runs[-1][0]:.6g}", f"{eff:.4f}",
                               f"{r['wall_seconds']:.4g}"] + [f"{ph[k] / tot:.4f}" for k in phases]))
open(csv, "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
/usr/bin/python3 "$here/tools/plot_scaling.py" "$csv" -o "$out/scaling_$mode.png"
echo "scaling.sh: wrote $csv and $out/scaling_$mode.png"
