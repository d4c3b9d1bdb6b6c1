#!/bin/bash
# ThreadSanitizer over the codec's unit tests (a developer's check, not part
# of ctest: it needs a build of its own).
#
#   testing/sanitizers/tsan.sh [BUILD_DIR]     (default /tmp/awc-tsan)
#
# Configures the VTK-free codec and its tests with clang and
# -fsanitize=thread, builds awc_codec_tests and runs it with four pool
# threads (AWC_NUM_THREADS=4), so that the parallel loops, the streams
# decoded ahead and the blocks' side-by-side work interleave.  Prints the
# number of reports; exits non-zero if there is any.  libomp (the hierarchy
# build's OpenMP loops) is not instrumented: the memset and free it calls
# for its reductions' own memory would show up as races, so reports from
# calls made inside it are suppressed (tsan.supp).  Left out:
#  - CellCoder.CorruptCellsAreRefusedWithTheirReason, which relies on
#    glibc's calloc mapping a forged 32 GB table without touching it:
#    ThreadSanitizer's allocator commits it (killed for memory).
# docs/BENCHMARKS.md ("Fuzzing and sanitizers") has the last run.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-/tmp/awc-tsan}
mkdir -p "$build"
cd "$build"
if [ ! -f CMakeCache.txt ]; then
  CC=clang CXX=clang++ cmake "$src" -DAWC_BUILD_PARAVIEW=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS="-fsanitize=thread -O1 -g" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" > cmake.log
fi
make -j"$(nproc)" awc_codec_tests > make.log
log="$build/tsan.log"
AWC_NUM_THREADS=4 TSAN_OPTIONS="halt_on_error=0 suppressions=$src/testing/sanitizers/tsan.supp" \
  ./testing/codec/awc_codec_tests --gtest_filter=-CellCoder.CorruptCellsAreRefusedWithTheirReason \
  > "$log" 2>&1 || { tail -20 "$log"; echo "tests failed under ThreadSanitizer ($log)"; exit 1; }
reports=$(grep -c "WARNING: ThreadSanitizer" "$log" || true)
tail -3 "$log"
echo "ThreadSanitizer reports: $reports ($log)"
[ "$reports" = 0 ]
