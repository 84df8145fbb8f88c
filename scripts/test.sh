#!/usr/bin/env bash
# The README's second command (and CI's): installs what is missing, builds,
# runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --preset full
