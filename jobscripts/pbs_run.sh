#!/bin/bash
# PBS (PBS Pro / OpenPBS) job for a long splitsph run that is cut into
# wall-time-limited jobs. Fill in the <...> fields and the variables below,
# then, from the folder that holds the case (paths relative to it):
#   qsub jobscripts/pbs_run.sh
# PBS has no "signal me before the limit" option (Slurm's --signal), so the
# run is wrapped in timeout, which sends SIGUSR1 to mpirun (Open MPI forwards
# it to the ranks) WALL - 300 s after the start: splitsph finishes the step,
# writes a checkpoint and exits 3, and this job resubmits itself; the next one
# continues with --restart latest. (Torque with Moab: "#PBS -l
# signal=USR1@300" instead of timeout.) Keep WALL equal to walltime below.
# Ranks per node x threads per rank fill the node's cores: on a 128-core
# node 16 x 8 (one rank per 8-core L3 domain), on a 64-core node 8 x 8
# (docs/hpc.md, "A 64- or 128-core node").
#PBS -N splitsph
#PBS -l select=<NODES>:ncpus=<TASKS_PER_NODE * THREADS>:mpiprocs=<TASKS_PER_NODE>:ompthreads=<THREADS>
#PBS -l walltime=<HH:MM:SS>
#PBS -A <ACCOUNT>
#PBS -j oe

CASE=cases/dambreak.yaml              # case file
OUT=out/dambreak                      # output folder, shared by every job of the chain
NP=4                                  # MPI ranks in all: NODES * TASKS_PER_NODE
WALL=3600                             # the walltime above, in seconds
SPLITSPH=build/splitsph               # the binary
SCRIPT=jobscripts/pbs_run.sh          # this file, to resubmit
SETS=()                               # e.g. (--set refinement.mode=dynamic)
THREADS=${OMP_NUM_THREADS:-1}         # OpenMP threads per rank (ompthreads above)
export OMP_PROC_BIND=close OMP_PLACES=cores

cd "$PBS_O_WORKDIR"
RESTART=()
ls "$OUT"/checkpoints/checkpoint_*.h5 >/dev/null 2>&1 && RESTART=(--restart latest)

timeout --preserve-status -s USR1 $((WALL - 300)) \
  mpirun -np "$NP" --map-by slot:PE="$THREADS" --bind-to core "$SPLITSPH" run "$CASE" --out "$OUT" \
  --threads "$THREADS" "${SETS[@]}" "${RESTART[@]}"
rc=$?

# 3: stopped early (signal or an OUT/STOP file) after a checkpoint: go on.
# To end a chain early: touch "$OUT/STOP" and qdel the queued job.
[ $rc -eq 3 ] && qsub "$SCRIPT"
exit $rc
