#!/usr/bin/env bash
# The project's main job, from a fresh clone: set up (packages + build), then
# run the transform benchmark on the shared sequences (../shared/data or
# $AWC_SHARED_DATA; a generated cloth mesh is always measured) and write the
# table to build/benchmarks/transform.md.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AWC_BUILD_DIR:-$here/build}"
"$here/tools/setup.sh"
mkdir -p "$build_dir/benchmarks"
"$build_dir/testing/benchmarks/awc_transform_benchmark" --out "$build_dir/benchmarks/transform.md" "$@"
