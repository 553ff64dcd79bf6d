#!/usr/bin/env bash
# The whole test suite on a fresh machine: install dependencies, build
# everything with warnings as errors, run every CTest test; then build it
# all again with clang under AddressSanitizer and UndefinedBehaviorSanitizer
# with the libFuzzer targets (build-fuzz/, no benchmarks, no MPI:
# docs/fuzzing.md), run its CTest tests there too (all but the two that drive
# the executable), and run each fuzz target
# for LIMBNAV_FUZZ_SECONDS (default 6) s. .ci/run calls this script. Each
# step's wall time is printed at the end.
#   LIMBNAV_SANITIZE=0 skips the sanitizer build, its tests and the fuzzing.
set -euo pipefail
cd "$(dirname "$0")/.."
# The test suite includes the MPI campaign tests (mpirun -np 1 and 2).
export LIMBNAV_WITH_MPI=${LIMBNAV_WITH_MPI:-1}
t0=$SECONDS
bash scripts/install_deps.sh
t1=$SECONDS
bash scripts/build.sh
t2=$SECONDS
(cd "${LIMBNAV_BUILD_DIR:-build}" && ctest --output-on-failure -j "$(nproc)" "$@")
t3=$SECONDS
echo "test: steps: install $((t1 - t0)) s, build $((t2 - t1)) s, tests $((t3 - t2)) s; total $((t3 - t0)) s"
if [[ "${LIMBNAV_SANITIZE:-1}" == "0" ]]; then exit 0; fi

SAN_DIR=${LIMBNAV_SANITIZE_BUILD_DIR:-build-fuzz}
# The fuzzing build: clang, ASan + UBSan (UB aborts), libFuzzer coverage.
# Warnings are errors in the gcc build above, the gate for warnings; here
# they are reported but not fatal (clang warns on other things than gcc).
LIMBNAV_BUILD_DIR=$SAN_DIR LIMBNAV_WITH_MPI=0 bash scripts/build.sh \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DLIMBNAV_FUZZ=ON -DLIMBNAV_BUILD_BENCH=OFF -DLIMBNAV_WERROR=OFF
t4=$SECONDS
# Every test but the two that drive the limbnav executable hundreds of times
# (cli_test, reliability_test: 254 s and 390 s under the sanitizers here,
# docs/fuzzing.md), to keep CI within its 30 minutes; they run in the gcc
# build above.
(cd "$SAN_DIR" && ctest --output-on-failure -j "$(nproc)" -E '^(cli_test|reliability_test)$' "$@")
t5=$SECONDS
LIMBNAV_BUILD_DIR=$SAN_DIR bash fuzz/run.sh all "${LIMBNAV_FUZZ_SECONDS:-6}"
t6=$SECONDS
echo "test: steps: install $((t1 - t0)) s, build $((t2 - t1)) s, tests $((t3 - t2)) s," \
     "sanitizer build $((t4 - t3)) s, sanitizer tests $((t5 - t4)) s, fuzzing $((t6 - t5)) s;" \
     "total $((t6 - t0)) s"
