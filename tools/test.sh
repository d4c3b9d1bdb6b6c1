#!/usr/bin/env bash
# The whole test suite, from a fresh clone: set up (packages + build), then
# every GoogleTest and pvbatch test through ctest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AWC_BUILD_DIR:-$here/build}"
"$here/tools/setup.sh"
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" "$@"
