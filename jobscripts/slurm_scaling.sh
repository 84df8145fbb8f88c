#!/bin/bash
# Slurm job for a weak or strong scaling series (bench/scaling.sh) in one
# allocation: the series runs 1, 2, 4, ... ranks inside it with srun, one
# after the other, and writes out/scaling/scaling_MODE.csv and .png. Fill in
# the <...> fields (the allocation must hold the largest rank count of
# RANKS, THREADS cores each) and the variables below, then, from the
# repository root:
#   sbatch jobscripts/slurm_scaling.sh
# For one job per rank count instead, submit this script once per count
# with RANKS set to it (sbatch --ntasks=N --export=ALL,RANKS=N ...); the
# efficiency column is then against that job's own smallest count, so
# recompute it from the CSVs' seconds_per_step.
#SBATCH --job-name=splitsph-scaling
#SBATCH --nodes=<NODES>
#SBATCH --ntasks=<LARGEST RANK COUNT>
#SBATCH --cpus-per-task=<THREADS>
#SBATCH --time=<HH:MM:SS>
#SBATCH --account=<ACCOUNT>
#SBATCH --exclusive
#SBATCH --output=splitsph-scaling-%j.log

MODE=${MODE:-strong}                     # weak | strong
DIMENSION=${DIMENSION:-3}                # 2 (cases/dambreak.yaml) | 3 (cases/dambreak_3d.yaml)
RANKS=${RANKS:-"1 2 4 8 16"}             # rank counts of the series
REFINE=${REFINE:-both}                   # on | off | both
DX=${DX:-}                               # default: 0.0520833 in 2D (230,400 particles per column), 0.3125 in 3D (204,800); weak: per rank
STEPS=${STEPS:-50}                       # steps per run
THREADS=${SLURM_CPUS_PER_TASK:-1}        # OpenMP threads per rank
OUT=${OUT:-out/scaling}
export OMP_PROC_BIND=close OMP_PLACES=cores

cd "$SLURM_SUBMIT_DIR"
bash bench/scaling.sh --mode "$MODE" --dimension "$DIMENSION" --ranks "$RANKS" --refine "$REFINE" ${DX:+--dx "$DX"} --steps "$STEPS" \
  --threads "$THREADS" --out "$OUT" --launcher "srun -n {np} --cpus-per-task=$THREADS --cpu-bind=cores"
