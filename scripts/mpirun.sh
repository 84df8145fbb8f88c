#!/usr/bin/env bash
# mpirun with what this machine needs: the variables that let Open MPI run as
# root, and --oversubscribe for more ranks than cores.
#   scripts/mpirun.sh -np 4 build/splitsph run cases/dambreak.yaml
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
exec mpirun --oversubscribe "$@"
