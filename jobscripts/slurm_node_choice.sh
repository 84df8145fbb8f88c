#!/bin/bash
# Slurm job that picks ranks per node x threads per rank for your case on
# your nodes (bench/node_choice.sh): one short run of the case for each
# choice that fills the nodes' cores, the repeats interleaved, and the table
# of time per step next to the dry run's halo per owned particle for each
# choice (docs/hpc.md, "A 64- or 128-core node"). Fill in the <...> fields
# and the variables below, then, from the repository root:
#   sbatch jobscripts/slurm_node_choice.sh
# Use the nodes (and their count) the production run will use; a few nodes
# are enough when the production run keeps the particles per core.
#SBATCH --job-name=splitsph-node-choice
#SBATCH --nodes=<NODES>
#SBATCH --ntasks-per-node=<CORES PER NODE>
#SBATCH --cpus-per-task=1
#SBATCH --time=<HH:MM:SS>
#SBATCH --account=<ACCOUNT>
#SBATCH --exclusive
#SBATCH --output=splitsph-node-choice-%j.log

CASE=cases/dambreak_3d.yaml                          # the case, as the production run will use it
SETS=()                                              # case keys, e.g. (resolution.dx=0.05 refinement.mode=dynamic)
CORES=${SLURM_NTASKS_PER_NODE:?}                     # cores per node (the --ntasks-per-node above)
CHOICES=${CHOICES:-}                                 # e.g. "128x1 64x2 32x4 16x8 8x16"; default: bench/node_choice.sh's
STEPS=${STEPS:-50}                                   # steps per run
OUT=${OUT:-out/node_choice}

cd "$SLURM_SUBMIT_DIR"
args=()
for s in "${SETS[@]}"; do args+=(--set "$s"); done
bash bench/node_choice.sh --cores-per-node "$CORES" --nodes "$SLURM_JOB_NUM_NODES" ${CHOICES:+--choices "$CHOICES"} \
  --steps "$STEPS" --out "$OUT" \
  --launcher "srun -n {np} --ntasks-per-node={rpn} --cpus-per-task={threads} --cpu-bind=cores" \
  "$CASE" "${args[@]}"
