#!/bin/bash
# The codec's unit tests under a sanitizer (a developer's check, not part of
# ctest: it needs a build of its own).
#
#   testing/sanitizers/run_tests.sh thread  [BUILD_DIR]   (default /tmp/awc-tsan)
#   testing/sanitizers/run_tests.sh address [BUILD_DIR]   (default /tmp/awc-asan)
#
# Configures the VTK-free codec and its tests with clang and
# -fsanitize=thread, or -fsanitize=address,undefined, builds
# awc_codec_tests and runs it with four pool threads (AWC_NUM_THREADS=4),
# so that the parallel loops, the streams decoded ahead and the blocks'
# side-by-side work interleave.  Prints the number of reports; exits
# non-zero if a test fails or anything is reported.
#  - thread: libomp (the hierarchy build's OpenMP loops) is not
#    instrumented; the memset and free it calls on its reductions' own
#    memory would show up as races, so reports from calls made inside it
#    are suppressed (tsan.supp).
#  - Both leave out CellCoder.CorruptCellsAreRefusedWithTheirReason, which
#    relies on glibc's calloc mapping a forged 32 GB table without touching
#    it: the sanitizers' allocators commit it (2 GB more at peak under
#    AddressSanitizer, killed for memory under ThreadSanitizer).
# docs/BENCHMARKS.md ("Fuzzing and sanitizers") has the last runs.
set -euo pipefail
mode=${1:-}
case "$mode" in
  thread) flags="-fsanitize=thread"; build=${2:-/tmp/awc-tsan} ;;
  address) flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined"; build=${2:-/tmp/awc-asan} ;;
  *) echo "usage: $0 thread|address [BUILD_DIR]" >&2; exit 2 ;;
esac
src=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$build"
cd "$build"
if [ ! -f CMakeCache.txt ]; then
  CC=clang CXX=clang++ cmake "$src" -DAWC_BUILD_PARAVIEW=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS="$flags -O1 -g" -DCMAKE_EXE_LINKER_FLAGS="$flags" > cmake.log
fi
make -j"$(nproc)" awc_codec_tests > make.log
log="$build/$mode.log"
AWC_NUM_THREADS=4 TSAN_OPTIONS="halt_on_error=0 suppressions=$src/testing/sanitizers/tsan.supp" \
  ./testing/codec/awc_codec_tests --gtest_filter=-CellCoder.CorruptCellsAreRefusedWithTheirReason \
  > "$log" 2>&1 || { tail -20 "$log"; echo "tests failed under the $mode sanitizer ($log)"; exit 1; }
reports=$(grep -c -E "WARNING: ThreadSanitizer|ERROR: AddressSanitizer|runtime error:" "$log" || true)
tail -3 "$log"
echo "$mode sanitizer reports: $reports ($log)"
[ "$reports" = 0 ]
