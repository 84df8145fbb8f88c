#!/usr/bin/env bash
# Ranks per node x threads per rank on a node of C cores: runs one case for
# each choice that fills the nodes, and prints, per choice, the measured time
# per step next to what the dry run (`splitsph plan --cores-per-node`) says of
# it (imbalance, halo copies per owned particle, copies that cross nodes).
#
#   bench/node_choice.sh --cores-per-node C [--nodes M] [--choices "RxT ..."]
#                        [--steps 50] [--repeat 3] [--launcher TEMPLATE]
#                        [--build build] [--out out/node_choice] CASE.yaml [--set key=value ...]
#
# --choices: the choices to run, each R ranks per node x T threads per rank
# (R x T = C; default: every power of two R dividing C with T <= 32, and C x 1).
# --launcher: the MPI launcher, {np} replaced by the rank count (M x R),
# {rpn} by R and {threads} by T; default `scripts/mpirun.sh -np {np} --map-by slot:PE={threads}
# --bind-to core` (this machine); on a cluster, e.g. `srun -n {np}
# --ntasks-per-node={rpn} --cpus-per-task={threads} --cpu-bind=cores`
# (jobscripts/slurm_node_choice.sh).
# Each run is `steps` steps with no output but run.json; time per step = the
# sum of run.json's phase_seconds / steps (set-up left out); the repeats are
# interleaved (all choices, then again) and the table gives the median.
# Writes OUT/node_choice.csv; prints the table. Timings mean something only
# when the M x C cores are there (a job that holds whole nodes).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cores="" nodes=1 choices="" steps=50 repeat=3 build="$here/build" out="$here/out/node_choice"
launcher="$here/scripts/mpirun.sh -np {np} --map-by slot:PE={threads} --bind-to core"
usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
case_file="" sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --cores-per-node) cores=$2; shift 2 ;;
    --nodes) nodes=$2; shift 2 ;;
    --choices) choices=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --launcher) launcher=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h | --help) usage ;;
    -*) echo "node_choice.sh: unknown option '$1'" >&2; usage ;;
    *) [ -z "$case_file" ] || { echo "node_choice.sh: one case file, not '$case_file' and '$1'" >&2; exit 2; }
       case_file=$1; shift ;;
  esac
done
[ -n "$case_file" ] || { echo "node_choice.sh: a case file is required" >&2; usage; }
[ -r "$case_file" ] || { echo "node_choice.sh: $case_file: cannot be read" >&2; exit 2; }
for v in "$cores" "$nodes" "$steps" "$repeat"; do
  [[ "$v" =~ ^[1-9][0-9]*$ ]] || { echo "node_choice.sh: --cores-per-node, --nodes, --steps, --repeat: '$v' is not a positive integer" >&2; exit 2; }
done
bin="$build/splitsph"
[ -x "$bin" ] || { echo "node_choice.sh: $bin: missing (bash scripts/build.sh)" >&2; exit 2; }
if [ -z "$choices" ]; then
  for ((r = cores; r >= 1; r /= 2)); do
    ((cores % r == 0 && cores / r <= 32)) && choices+="${choices:+ }${r}x$((cores / r))"
    ((r == 1)) && break
  done
fi
for c in $choices; do
  [[ "$c" =~ ^([1-9][0-9]*)x([1-9][0-9]*)$ ]] || { echo "node_choice.sh: --choices: '$c' is not RxT" >&2; exit 2; }
  ((BASH_REMATCH[1] * BASH_REMATCH[2] == cores)) || { echo "node_choice.sh: --choices: $c does not fill $cores cores" >&2; exit 2; }
done
mkdir -p "$out"
run_sets=(--set "time.max_steps=$steps" --set output.snapshot_every=0 --set output.diagnostics_every=1000000
          --set output.checkpoint_at_end=false)
runs=()
for ((k = 1; k <= repeat; k++)); do
  for c in $choices; do
    r=${c%x*} t=${c#*x} np=$((nodes * ${c%x*}))
    dir="$out/${c}_r$k"
    rm -rf "$dir"
    l=${launcher//\{np\}/$np}
    l=${l//\{rpn\}/$r}
    cmd=(${l//\{threads\}/$t} "$bin" run "$case_file" --quiet --threads "$t" --out "$dir" "${sets[@]}" "${run_sets[@]}")
    echo "node_choice.sh: [repeat $k] ${cmd[*]}" >&2
    OMP_NUM_THREADS=$t OMP_PROC_BIND=close OMP_PLACES=cores "${cmd[@]}" >"$dir.log" 2>&1 ||
      { echo "node_choice.sh: the $c run failed: see $dir.log" >&2; exit 1; }
    runs+=("$c:$dir/run.json")
  done
done
plan="$out/plan.json"
"$bin" plan "$case_file" "${sets[@]}" --ranks "$((nodes * cores))" --cores-per-node "$cores" --nodes "$nodes" --json \
  >"$plan" 2>"$out/plan.log" || { echo "node_choice.sh: splitsph plan failed: see $out/plan.log" >&2; exit 1; }
/usr/bin/python3 - "$out/node_choice.csv" "$plan" "$nodes" "$cores" "${runs[@]}" <<'PY'
import json, statistics, sys
csv, plan_file, nodes, cores = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
plan = {(c["ranks_per_node"], c["threads_per_rank"]): c for c in json.load(open(plan_file))["hybrid"]["choices"]}
by = {}
for item in sys.argv[5:]:
    choice, path = item.split(":", 1)
    r = json.load(open(path))
    by.setdefault(choice, []).append((sum(r["phase_seconds"].values()) / r["steps"], r))
rows = ["ranks_per_node,threads_per_rank,ranks,repeats,particles,seconds_per_step,seconds_per_step_min,"
        "seconds_per_step_max,particle_steps_per_second_per_node,plan_imbalance,plan_halo_per_owned,"
        "plan_internode_per_owned"]
print(f"{nodes} node(s) of {cores} cores:")
print("| ranks/node x threads | ranks | s per step (median, min-max) | particle-steps/s per node "
      "| plan: imbalance | halo per owned | from other nodes per owned |")
print("|---|---|---|---|---|---|---|")
for choice, runs in by.items():
    rpn, t = (int(v) for v in choice.split("x"))
    ts = sorted(x[0] for x in runs)
    med = statistics.median(ts)
    n = runs[0][1]["final_particles"]
    p = plan.get((rpn, t), {})
    rows.append(",".join(str(v) for v in (rpn, t, rpn * nodes, len(runs), n, f"{med:.6g}", f"{ts[0]:.6g}",
                                           f"{ts[-1]:.6g}", f"{n / med / nodes:.6g}", p.get("imbalance", ""),
                                           p.get("halo_per_owned", ""), p.get("internode_halo_per_owned", ""))))
    print(f"| {rpn} x {t} | {rpn * nodes} | {med:.4g} ({ts[0]:.4g}-{ts[-1]:.4g}) | {n / med / nodes:.4g} "
          f"| {p.get('imbalance', float('nan')):.3f} | {p.get('halo_per_owned', float('nan')):.3f} "
          f"| {p.get('internode_halo_per_owned', float('nan')):.3f} |")
open(csv, "w").write("\n".join(rows) + "\n")
print(f"\n{csv}")
PY
