#!/usr/bin/env bash
# Strong scaling 1 -> 2 ranks on the dam break at 230,400 particles with
# refinement active (a zone criterion splits the upper right quarter of the
# column in the first wave: 57,600 parents -> +172,800 particles, then the
# rebalancer moves the load). Prints wall times, the parallel efficiency
# T1 / (2 T2) and the per-phase shares of step time on rank 0.
#   bench/strong_scaling.sh [BUILD_DIR] [STEPS]
set -euo pipefail
build=${1:-build}
steps=${2:-30}
here=$(cd "$(dirname "$0")/.." && pwd)
args=(--dx 0.0520833 --steps "$steps" --repeat 1 --no-bare
      --set refinement.mode=dynamic --set refinement.criterion=zone
      --set 'refinement.zones=[{lower: [12.5, 12.5], upper: [25, 25]}]')
declare -A wall
for np in 1 2; do
  out=$("$here/scripts/mpirun.sh" -np "$np" "$build/bench/bench_throughput" "${args[@]}")
  echo "np $np: $(echo "$out" | grep particles)"
  wall[$np]=$(echo "$out" | sed -n 's/^wall \([0-9.]*\) s.*/\1/p')
done
awk -v t1="${wall[1]}" -v t2="${wall[2]}" 'BEGIN { printf "T1 %.3f s  T2 %.3f s  speed-up %.3f  parallel efficiency %.1f%%\n", t1, t2, t1 / t2, 100 * t1 / (2 * t2) }'
