#!/usr/bin/env bash
# The README demo, from a fresh clone: set up (packages + build), simulate
# the default cloth scene with Bullet (128 x 128 nodes, 100 frames), compress
# it to .awc through the ParaView writer, read it back through the reader at
# two budgets, print a report and write a picture and a rate-distortion plot
# to build/demo/.  The transform and codec benchmarks are separate commands
# (docs/BENCHMARKS.md).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AWC_BUILD_DIR:-$here/build}"
"$here/tools/setup.sh"
out="$build_dir/demo"
rm -rf "$out"
mkdir -p "$out"
echo "demo: simulating the cloth scene (Bullet soft body) into $out/cloth"
"$build_dir/testing/simulation/awc_simulate" cloth --output "$out/cloth" --quiet
echo "demo: compressing and reading back through ParaView"
# Debian's pvbatch needs an X server to render the picture.
if command -v xvfb-run > /dev/null; then
  xvfb-run -a pvbatch "$here/tools/demo.py" "$build_dir" "$out"
else
  pvbatch "$here/tools/demo.py" "$build_dir" "$out"
fi
