#!/bin/bash
# Slurm job for a long splitsph run that is cut into wall-time-limited jobs.
# Fill in the <...> fields and the variables below, then, from the folder
# that holds the case (all paths are relative to where you call sbatch):
#   sbatch jobscripts/slurm_run.sh
# 300 s before the time limit Slurm sends SIGUSR1 to the tasks of srun (no
# "B:": that would signal only this shell, which would then have to forward
# it); splitsph finishes the step, writes a checkpoint and exits 3, and this
# job resubmits itself, and the next one continues with --restart latest.
# Leave 300 s to spare for a checkpoint write at the job's size.
#SBATCH --job-name=splitsph
# Ranks per node x threads per rank fill the node's cores: on a 128-core
# node 16 x 8 (one rank per 8-core L3 domain), on a 64-core node 8 x 8;
# docs/hpc.md "A 64- or 128-core node", and jobscripts/slurm_node_choice.sh
# to measure the choice for your case.
#SBATCH --nodes=<NODES>
#SBATCH --ntasks-per-node=<RANKS PER NODE>
#SBATCH --cpus-per-task=<THREADS>
#SBATCH --hint=nomultithread
#SBATCH --time=<HH:MM:SS>
#SBATCH --account=<ACCOUNT>
#SBATCH --signal=USR1@300
#SBATCH --output=splitsph-%j.log

CASE=cases/dambreak.yaml              # case file
OUT=out/dambreak                      # output folder, shared by every job of the chain
NP=$SLURM_NTASKS                      # MPI ranks: nodes x ranks per node
SPLITSPH=build/splitsph               # the binary
SCRIPT=jobscripts/slurm_run.sh        # this file, to resubmit (sbatch runs a copy of it)
SETS=()                               # e.g. (--set refinement.mode=dynamic)
THREADS=${SLURM_CPUS_PER_TASK:-1}     # OpenMP threads per rank (the --cpus-per-task above)
export OMP_PROC_BIND=close OMP_PLACES=cores

cd "$SLURM_SUBMIT_DIR"
RESTART=()
ls "$OUT"/checkpoints/checkpoint_*.h5 >/dev/null 2>&1 && RESTART=(--restart latest)

# Each rank bound to its THREADS cores (docs/hpc.md, "Threads and binding").
srun -n "$NP" --cpus-per-task="$THREADS" --cpu-bind=cores "$SPLITSPH" run "$CASE" --out "$OUT" \
  --threads "$THREADS" "${SETS[@]}" "${RESTART[@]}"
rc=$?

# 3: stopped early (signal or an OUT/STOP file) after a checkpoint: go on.
# To end a chain early: touch "$OUT/STOP" and scancel the queued job.
[ $rc -eq 3 ] && sbatch "$SCRIPT"
exit $rc
