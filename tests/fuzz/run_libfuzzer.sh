#!/usr/bin/env bash
# A short, reproducible libFuzzer run of one reader: the seed inputs are
# copied into a scratch corpus (libFuzzer adds to its corpus directory, which
# must not be the source tree), then the fuzzer tries RUNS inputs from a
# fixed seed: a count, not a time, so that a faster or slower machine tries
# the same inputs.
# Usage: [FUZZ_MAX_LEN=BYTES] run_libfuzzer.sh FUZZER RUNS SEED_FILE... (inputs of
# at most 64 KiB unless FUZZ_MAX_LEN says more)
set -euo pipefail
fuzzer=$1
runs=$2
shift 2
artifacts=$(pwd)  # crash inputs are kept here (ctest: the build's tests folder)
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
cp "$@" "$corpus/"
"$fuzzer" -seed=1 -artifact_prefix="$artifacts/$(basename "$fuzzer")-" -runs="$runs" -timeout=60 -rss_limit_mb=2048 -max_len="${FUZZ_MAX_LEN:-65536}" \
  -print_final_stats=1 "$corpus"
