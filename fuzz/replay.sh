#!/usr/bin/env bash
# Replays a seed corpus and the regression inputs (when that directory
# exists) through a libFuzzer binary without fuzzing (-runs=0): the CTest
# test of a fuzz target in the LIMBNAV_FUZZ build.
#   replay.sh FUZZER CORPUS_DIR REGRESSION_DIR
set -euo pipefail
[[ $# -eq 3 ]] || { echo "replay: usage: replay.sh FUZZER CORPUS_DIR REGRESSION_DIR" >&2; exit 2; }
[[ -d "$2" ]] || { echo "replay: corpus directory $2 is missing" >&2; exit 2; }
dirs=("$2")
[[ -d "$3" ]] && dirs+=("$3")
exec "$1" -runs=0 "${dirs[@]}"
