#!/usr/bin/env bash
# mpirun with what this machine needs: the variables that let Open MPI run as
# root, and --oversubscribe for more ranks than cores.
#   scripts/mpirun.sh -np 4 build/splitsph run cases/dambreak.yaml
# With `--threads N` (N > 1) in the command and no binding option given, the
# ranks are not bound (--bind-to none): Open MPI would bind each to one core
# and the threads would share it (docs/hpc.md, "Threads and binding").
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
bind=()
prev=""
for a in "$@"; do
  case "$a" in --bind-to | --bind-to=* | --map-by | --map-by=*) bind=(); break ;; esac
  if [[ "$prev" == "--threads" && "$a" =~ ^[0-9]+$ && "$a" -gt 1 ]]; then bind=(--bind-to none); fi
  prev="$a"
done
exec mpirun --oversubscribe "${bind[@]}" "$@"
