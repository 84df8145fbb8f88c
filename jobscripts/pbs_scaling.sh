#!/bin/bash
# PBS (PBS Pro / OpenPBS) job for a weak or strong scaling series
# (bench/scaling.sh) in one allocation: the series runs 1, 2, 4, ... ranks
# inside it with mpirun, one after the other, and writes
# out/scaling/scaling_MODE.csv and .png. Fill in the <...> fields (the
# allocation must hold the largest rank count of RANKS, THREADS cores each)
# and the variables below, then, from the repository root:
#   qsub jobscripts/pbs_scaling.sh
# For one job per rank count, qsub it once per count with -v RANKS=N (and a
# select for N ranks).
#PBS -N splitsph-scaling
#PBS -l select=<NODES>:ncpus=<TASKS_PER_NODE * THREADS>:mpiprocs=<TASKS_PER_NODE>:ompthreads=<THREADS>
#PBS -l walltime=<HH:MM:SS>
#PBS -l place=excl
#PBS -A <ACCOUNT>
#PBS -j oe

MODE=${MODE:-strong}                     # weak | strong
DIMENSION=${DIMENSION:-3}                # 2 (cases/dambreak.yaml) | 3 (cases/dambreak_3d.yaml)
RANKS=${RANKS:-"1 2 4 8 16"}             # rank counts of the series
REFINE=${REFINE:-both}                   # on | off | both
DX=${DX:-}                               # default: 0.0520833 in 2D (230,400 particles per column), 0.3125 in 3D (204,800); weak: per rank
STEPS=${STEPS:-50}                       # steps per run
THREADS=${OMP_NUM_THREADS:-1}            # OpenMP threads per rank (ompthreads above)
OUT=${OUT:-out/scaling}
export OMP_PROC_BIND=close OMP_PLACES=cores

cd "$PBS_O_WORKDIR"
# Each rank bound to its THREADS cores (docs/hpc.md, "Threads and binding").
bash bench/scaling.sh --mode "$MODE" --dimension "$DIMENSION" --ranks "$RANKS" --refine "$REFINE" ${DX:+--dx "$DX"} --steps "$STEPS" \
  --threads "$THREADS" --out "$OUT" \
  --launcher "mpirun -np {np} --map-by slot:PE=$THREADS --bind-to core -x OMP_NUM_THREADS -x OMP_PROC_BIND -x OMP_PLACES"
