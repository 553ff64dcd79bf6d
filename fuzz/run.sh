#!/usr/bin/env bash
# Runs one fuzz target (or all, one after the other) for a bounded time, on
# one core. Needs the libFuzzer build (docs/fuzzing.md):
#   LIMBNAV_BUILD_DIR=build-fuzz LIMBNAV_WITH_MPI=0 bash scripts/build.sh \
#     -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DLIMBNAV_FUZZ=ON \
#     -DLIMBNAV_BUILD_BENCH=OFF -DLIMBNAV_WERROR=OFF
#   bash fuzz/run.sh TARGET SECONDS [LIBFUZZER_ARGS...]   e.g. segments 600
#   bash fuzz/run.sh all SECONDS                          every target
# The working corpus is out/fuzz/TARGET/corpus (new inputs go there, never
# into fuzz/corpus/); the seeds (fuzz/corpus/TARGET) and the regression
# inputs (tests/fuzz_regressions/TARGET) are read too. A crash leaves its
# input in out/fuzz/TARGET/ (crash-*, timeout-*, oom-*) and exits non-zero:
# copy it to tests/fuzz_regressions/TARGET/ with the fix. The final stats
# (executions, exec/s, corpus size, coverage) are printed at the end.
# LIMBNAV_BUILD_DIR (default build-fuzz), LIMBNAV_FUZZ_OUT (default out/fuzz).
# On both cores: TARGET SECONDS -runs=N -jobs=2 -workers=2 runs two jobs of
# N executions each; libFuzzer then writes each job's log to fuzz-J.log in
# the repository directory (ignored by git), not to last.log.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGETS=(scenario calibration frames_csv measurements_csv segments windows
         limb_points png oem limb_chain)
if [[ $# -lt 2 || ! "$2" =~ ^[0-9]+$ ]]; then
  echo "fuzz/run.sh: usage: fuzz/run.sh TARGET|all SECONDS [LIBFUZZER_ARGS...]" \
       "(targets: ${TARGETS[*]})" >&2
  exit 2
fi
target=$1 seconds=$2
shift 2
BUILD_DIR=${LIMBNAV_BUILD_DIR:-build-fuzz}
OUT=${LIMBNAV_FUZZ_OUT:-out/fuzz}
if [[ "$target" == "all" ]]; then
  for t in "${TARGETS[@]}"; do bash fuzz/run.sh "$t" "$seconds" "$@"; done
  exit 0
fi
if [[ ! " ${TARGETS[*]} " =~ " $target " ]]; then
  echo "fuzz/run.sh: unknown target '$target' (targets: ${TARGETS[*]})" >&2
  exit 2
fi
bin=$BUILD_DIR/fuzz/fuzz_$target
if [[ ! -x "$bin" ]]; then
  echo "fuzz/run.sh: $bin not found: build with -DLIMBNAV_FUZZ=ON (see the header of fuzz/run.sh)" >&2
  exit 2
fi
mkdir -p "$OUT/$target/corpus"
dirs=("$OUT/$target/corpus" "fuzz/corpus/$target")
[[ -d "tests/fuzz_regressions/$target" ]] && dirs+=("tests/fuzz_regressions/$target")
export LIMBNAV_DATASETS=${LIMBNAV_DATASETS:-$PWD/datasets}
export LIMBNAV_CALIBRATION=${LIMBNAV_CALIBRATION:-$PWD/calibration}
echo "fuzz/run.sh: $target for $seconds s"
# -timeout: one input running longer than 30 s is reported as a hang;
# -rss_limit_mb: more than 2 GB is reported as out-of-memory.
set +e
"$bin" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$OUT/$target/" "$@" "${dirs[@]}" \
  2>&1 | tee "$OUT/$target/last.log" | grep -v -E '^#[0-9]+\s+(NEW|REDUCE|pulse)'
status=${PIPESTATUS[0]}
set -e
if [[ $status -ne 0 ]]; then
  echo "fuzz/run.sh: $target FAILED (exit $status); log $OUT/$target/last.log, input in $OUT/$target/" >&2
  exit 1
fi
