#!/usr/bin/env bash
# Mutation fuzzing of every parser (tracks, replays, journals, sample streams, settings,
# profiles, study and participant files, the airframe, recordings, PNG images): N mutants each
# (default 1,000,000), asserting no panic and no input over 5 s,
# and printing the counts. CI runs the same test with 300 per parser.
#
#   scripts/fuzz.sh [N]          (GAZERACE_FUZZ_ONLY=study,participant,image for some only)
set -euo pipefail
cd "$(dirname "$0")/.."
GAZERACE_FUZZ_INPUTS="${1:-1000000}" cargo test --release --test fuzz -- --nocapture 2>&1 \
    | grep -E '^fuzz |test result|panicked'
