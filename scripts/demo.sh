#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, runs the
# default dam break on 2 MPI ranks and plots its surge front against
# Martin & Moyce (out/dambreak/surge_front.png).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
scripts/mpirun.sh -np 2 build/splitsph run cases/dambreak.yaml --out out/dambreak
/usr/bin/python3 tools/plot_surge.py out/dambreak -o out/dambreak/surge_front.png
echo "demo: wrote out/dambreak/surge_front.png (snapshots: out/dambreak/snapshots.xdmf)"
