#!/usr/bin/env bash
# Runs the decoder fuzzer for a fixed time on a fresh seed corpus.
#   run_fuzzer.sh FUZZER SEEDS_PROGRAM SECONDS [WORKDIR]
# ctest runs it briefly; for a longer campaign:
#   testing/fuzz/run_fuzzer.sh build/testing/fuzz/awc_decoder_fuzzer \
#     build/testing/fuzz/awc_fuzz_seeds 3600 /tmp/awc-fuzz-campaign
set -euo pipefail
# Absolute paths: the fuzzer runs inside the work directory.
fuzzer="$(realpath "$1")" seeds="$(realpath "$2")" seconds="$3"
work="${4:-$(mktemp -d /tmp/awc-fuzz-XXXXXX)}"
mkdir -p "$work/corpus"
"$seeds" "$work/corpus"
cd "$work"
# -rss_limit_mb catches unbounded allocation; -timeout catches hangs.
"$fuzzer" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=10 -print_final_stats=1 corpus
