#!/usr/bin/env bash
# The main job on a fresh machine: install dependencies, build the limbnav
# executable (only what it needs; scripts/test.sh builds everything), and run
# the whole chain on the built-in default scenario into ${1:-out/default}.
# Each step's wall time is printed at the end.
# An existing dataset is never replaced: without an argument, a second run
# writes out/default-2 (then -3, ...); a directory given as $1 must not
# exist yet (`limbnav run` refuses it, exit 2).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/default}
if [[ -e "$OUT" && -n "$(ls -A "$OUT" 2>/dev/null)" ]]; then
  if [[ $# -ge 1 ]]; then
    echo "main: $OUT exists; give a directory that does not (nothing was changed)" >&2
    exit 2
  fi
  n=2
  while [[ -e "out/default-$n" ]]; do n=$((n + 1)); done
  echo "main: out/default exists and is kept (with any results added to it); this run writes out/default-$n"
  OUT=out/default-$n
fi
t0=$SECONDS
bash scripts/install_deps.sh
t1=$SECONDS
bash scripts/build.sh --target limbnav
t2=$SECONDS
./build/apps/limbnav run --out "$OUT"
t3=$SECONDS
echo "main: steps: install $((t1 - t0)) s, build $((t2 - t1)) s, run $((t3 - t2)) s; total $((t3 - t0)) s"
echo "main: results in $OUT; open $OUT/summary.md first"
