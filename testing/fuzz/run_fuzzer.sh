#!/usr/bin/env bash
# Runs a fuzzer for a fixed time on a fresh seed corpus.
#   run_fuzzer.sh [--seed-arg ARG]... [--corpus DIR]... FUZZER SEEDS_PROGRAM SECONDS [WORKDIR]
#   run_fuzzer.sh --replay FUZZER DIR
# SEEDS_PROGRAM [ARG...] CORPUS writes the seeds ("none": no seed program);
# each --corpus DIR adds the files in DIR (kept reproducers) to the seeds.
# ctest runs it briefly; for a longer campaign:
#   testing/fuzz/run_fuzzer.sh build/testing/fuzz/awc_decoder_fuzzer \
#     build/testing/fuzz/awc_fuzz_seeds 3600 /tmp/awc-fuzz-campaign
#   testing/fuzz/run_fuzzer.sh --seed-arg --encoder --corpus testing/fuzz/corpus/encoder \
#     build/testing/fuzz/awc_encoder_fuzzer build/testing/fuzz/awc_fuzz_seeds 3600 /tmp/awc-encoder-campaign
set -euo pipefail
if [[ "${1:-}" == --replay ]]; then
  # run_fuzzer.sh --replay FUZZER DIR: every file in DIR (kept reproducers)
  # once; fails on the first that still crashes.
  shopt -s nullglob
  files=()
  for f in "$3"/*; do [[ -f "$f" && "$f" != *.md ]] && files+=("$f"); done
  [[ ${#files[@]} -gt 0 ]] || { echo "no reproducers in $3"; exit 0; }
  exec "$2" -rss_limit_mb=1024 -timeout=10 "${files[@]}"
fi
seed_args=() extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seed-arg) seed_args+=("$2"); shift 2 ;;
    --corpus) extra+=("$(realpath "$2")"); shift 2 ;;
    *) break ;;
  esac
done
# Absolute paths: the fuzzer runs inside the work directory.
fuzzer="$(realpath "$1")" seconds="$3"
seeds="$2"
[[ "$seeds" == none ]] || seeds="$(realpath "$seeds")"
work="${4:-$(mktemp -d /tmp/awc-fuzz-XXXXXX)}"
mkdir -p "$work/corpus"
[[ "$seeds" == none ]] || "$seeds" "${seed_args[@]}" "$work/corpus"
for dir in "${extra[@]}"; do
  if [[ -d "$dir" ]]; then
    find "$dir" -maxdepth 1 -type f ! -name '*.md' -exec cp {} "$work/corpus/" \;
  fi
done
cd "$work"
# -rss_limit_mb catches unbounded allocation; -timeout catches hangs.
"$fuzzer" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=10 -print_final_stats=1 corpus
