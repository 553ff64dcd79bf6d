#!/usr/bin/env bash
# Simulates and processes datasets for the campaigns over independent
# datasets (docs/mc.md): for each replica N given, `limbnav simulate
# --replica N` (the default scenario's arc and sensor, its own pointing,
# noise, roughness and knowledge seeds) into ROOT/rN, then `limbnav process`
# of both image sets with the default and the paper configurations
# (DELETE_IMAGES=1 then deletes the images, 1.2 GB a dataset: the campaigns,
# the batch and the tuning read the limb points and frames.csv, but a
# changed chain needs the images again). Existing complete datasets are
# skipped, so a run that was stopped is resumed by running it again.
#   bash scripts/make_datasets.sh ROOT N [N ...] [-- extra simulate flags]
set -euo pipefail
cd "$(dirname "$0")/.."
LIMBNAV=${LIMBNAV:-build/apps/limbnav}
ROOT=${1:?usage: make_datasets.sh ROOT N [N ...] [-- simulate flags]}
shift
REPLICAS=()
while [[ $# -gt 0 && "$1" != "--" ]]; do REPLICAS+=("$1"); shift; done
[[ "${1:-}" == "--" ]] && shift
EXTRA=("$@")
mkdir -p "$ROOT"
for n in "${REPLICAS[@]}"; do
  dir="$ROOT/r$n"
  if [[ -f "$dir/.complete" ]]; then echo "make_datasets: $dir complete"; continue; fi
  start=$SECONDS
  # Not marked complete: what is there is an unfinished earlier run.
  "$LIMBNAV" simulate --quiet --overwrite --replica "$n" --str "${EXTRA[@]}" --out "$dir"
  for set in nominal overexposed; do
    for config in default paper; do
      "$LIMBNAV" process --quiet --dataset "$dir" --images "$set" --config "$config" > /dev/null
    done
  done
  if [[ "${DELETE_IMAGES:-0}" == "1" ]]; then
    rm -rf "$dir/images/nominal" "$dir/images/overexposed"
  fi
  touch "$dir/.complete"
  echo "make_datasets: $dir in $((SECONDS - start)) s"
done
