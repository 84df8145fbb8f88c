#!/usr/bin/env bash
# The plotting tools read 3D outputs: plot_particles (projected on x-z and
# x-y), plot_water_height ((x, y) probes), plot_probes (with v_z),
# plot_surge, on the 3D run of ranks3d_run_np1. Usage: tools_3d.sh SOURCE_DIR RUN_DIR
set -euo pipefail
src=$1
run=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
py=/usr/bin/python3
$py "$src/tools/plot_particles.py" "$run"/snapshots/snapshot_00000{0,1}.h5 -o "$out/p.png" --color level
$py "$src/tools/plot_particles.py" "$run/snapshots/snapshot_000001.h5" -o "$out/pxy.png" --plane xy
$py "$src/tools/plot_water_height.py" "$run" -o "$out/h.png" --probes 5,5
$py "$src/tools/plot_probes.py" "$run" -o "$out/pr.png" --field vz
$py "$src/tools/plot_surge.py" "$run" -o "$out/s.png" > /dev/null
for f in p pxy h pr s; do [[ -s $out/$f.png ]] || { echo "FAIL: $f.png not written"; exit 1; }; done
# A 2D-only field on a 3D run and a 3D-only one on a 2D file are refused with a message.
if $py "$src/tools/plot_water_height.py" "$run" -o "$out/x.png" --probes 5 2> "$out/err"; then
  echo "FAIL: --probes 5 (an x alone) accepted for (x, y) probes"; exit 1
fi
grep -q "no run has a probe" "$out/err"
echo "tools_3d: ok"
