#!/usr/bin/env bash
# The figures of docs/results.md "Knowledge is not truth": the default
# (realistic) dataset and the ideal-world one, each through both limb
# chains on both image sets with --evaluate and a 500-run campaign of the
# default chain, then the error budget: each mismatch of the realistic
# world switched back to ideal on its own (`simulate --ideal PART`) with
# the radius error of the nominal default chain and a 100-run campaign of
# both sets.
#
# camera, attitude and sensor_model change only what the navigator is told
# (calibration.yaml, the knowledge columns of frames.csv), not the images,
# so their datasets are simulated with --norender and take the realistic
# dataset's images and STR outputs (the script checks that the truth
# columns are the same). Every step is skipped when its output exists, so
# a stopped run resumes. Logs: ROOT/logs/.
#   bash scripts/knowledge_results.sh ROOT [STEP ...]
# STEP: main (realistic and ideal datasets), budget (the error budget:
# budget_world, the renderer's parts, then budget_knowledge, the
# navigator's); default: main and budget. The realistic baseline of the
# budget is main's realistic dataset, with 100 instead of 500 runs;
# The PSF row and the tuning dataset use every 4th frame (217), for time.
# calibrated: the limb-radius bias and Sun offset of the default chain
# measured against the truth of a tuning dataset (replica 101: other pointing, noise,
# roughness and knowledge seeds) and written into a copy of the default
# dataset's pre-flight calibration, one per image set, then the default
# dataset processed and its campaign run with it (tuning on replica 101,
# evaluation on replica 0); batchcal: `limbnav batch` calibrates the
# default dataset from its own nominal limb points (no truth), and both
# image sets are processed and their campaigns run with that file;
# batchcal_terrain: the same batch from calibrated's limb calibration of
# the tuning replica 101 with --sun_offset --terrain_points, nominal set.
set -euo pipefail
cd "$(dirname "$0")/.."
LIMBNAV=${LIMBNAV:-build/apps/limbnav}
ROOT=${1:?usage: knowledge_results.sh ROOT [STEP ...]}
shift
STEPS=("$@")
[[ ${#STEPS[@]} -gt 0 ]] || STEPS=(main budget)
mkdir -p "$ROOT/logs"
LOGS=$ROOT/logs

simulate() {  # NAME FLAGS...
  local name=$1; shift
  if [[ -f "$ROOT/$name/frames.csv" ]]; then return; fi
  echo "knowledge_results: simulate $name $*"
  "$LIMBNAV" simulate --quiet --out "$ROOT/$name" "$@" > "$LOGS/simulate-$name.txt"
}

process() {  # NAME SET CONFIG
  local name=$1 set=$2 config=$3
  if [[ -f "$ROOT/$name/results/$set-$config/evaluation.md" ]]; then return; fi
  echo "knowledge_results: process $name $set $config"
  local frames=()
  [[ "$name" == *every4 || "$name" == ideal-psf || "$name" == tune101* ]] && frames=(--frames "$EVERY4")
  "$LIMBNAV" process --quiet --dataset "$ROOT/$name" --images "$set" \
    --config "$config" --evaluate "${frames[@]}" > "$LOGS/process-$name-$set-$config.txt"
}

campaign() {  # NAME SET RUNS
  local name=$1 set=$2 runs=$3
  local log="$LOGS/montecarlo-$name-$set-$runs.txt"
  if [[ -s "$log" ]] && grep -q "ANEES\|all .* runs diverged" "$log"; then return; fi
  echo "knowledge_results: montecarlo $name $set ($runs runs)"
  "$LIMBNAV" montecarlo --quiet --dataset "$ROOT/$name" --images "$set" \
    --config default --runs "$runs" --threads 2 \
    --out "$ROOT/$name/results/$set-default/mc$runs" > "$log"
}

source scripts/borrow_images.sh
borrow_images() {  # NAME [FROM]: images and STR outputs of FROM (realistic)
  borrow_images_into "$ROOT" "$1" "${2:-realistic}"
}

# Every 4th frame of the arc (0, 4, ..., 864): 217 frames.
EVERY4=$(seq -s, 0 4 864)

subset_of_realistic() {  # NAME: the realistic dataset, only EVERY4 processed
  local name=$1
  if [[ ! -f "$ROOT/$name/calibration.yaml" ]]; then
    mkdir -p "$ROOT/$name"
    cp "$ROOT/realistic/frames.csv" "$ROOT/realistic/scenario.yaml" "$ROOT/$name/"
    borrow_images "$name"
    cp "$ROOT/realistic/calibration.yaml" "$ROOT/$name/"
  fi
}

budget_row() {  # NAME: both image sets, default chain, 100-run campaigns
  for set in nominal overexposed; do
    process "$1" "$set" default
    campaign "$1" "$set" 100
  done
}

for step in "${STEPS[@]}"; do
  case "$step" in
    main)
      simulate realistic --str
      budget_row realistic
      simulate ideal --world ideal --str
      for name in realistic ideal; do
        for set in nominal overexposed; do
          for config in default paper; do process "$name" "$set" "$config"; done
          campaign "$name" "$set" 500
        done
      done
      ;;
    budget_world)  # the renderer's models: photometry, roughness, PSF
      simulate realistic --str
      budget_row realistic
      for part in photometry roughness; do
        simulate "ideal-$part" --ideal "$part"
        budget_row "ideal-$part"
      done
      # The PSF on every 4th frame (a realistic render is ~15 CPU minutes),
      # against the realistic dataset's same frames.
      simulate ideal-psf --ideal psf --frames "$EVERY4"
      subset_of_realistic realistic-every4
      budget_row ideal-psf
      budget_row realistic-every4
      ;;
    budget_knowledge)  # what the navigator is told: sensor model, camera, attitude
      simulate realistic --str
      budget_row realistic
      for part in sensor_model camera attitude; do
        simulate "ideal-$part" --ideal "$part" --norender
        borrow_images "ideal-$part"
        budget_row "ideal-$part"
      done
      ;;
    budget)
      bash "$0" "$ROOT" budget_world budget_knowledge
      ;;
    calibrated)  # the limb errors measured on replica 101, applied to the default dataset
      # The images of replica 101, and what a ground team simulating its own
      # instrument knows of them: exact camera, attitude and sensor model
      # (the chain's errors from the world's models alone, which is what
      # the limb calibration holds; the flight camera is the batch's).
      simulate tune101 --replica 101 --str --frames "$EVERY4"
      simulate tune101-exact --replica 101 --ideal camera,attitude,sensor_model \
        --norender --frames "$EVERY4"
      borrow_images tune101-exact tune101
      for set in nominal overexposed; do
        process tune101-exact "$set" default
        name="realistic-limbcal-$set"
        if [[ ! -f "$ROOT/$name/calibration.yaml" ]]; then
          mkdir -p "$ROOT/$name"
          cp "$ROOT/realistic/frames.csv" "$ROOT/realistic/scenario.yaml" "$ROOT/$name/"
          borrow_images "$name"
          /usr/bin/python3 scripts/limb_bias_calibration.py "$ROOT/tune101-exact" "$set" \
            "$ROOT/realistic/calibration.yaml" > "$ROOT/$name/calibration.yaml.tmp" \
            2> "$LOGS/limbcal-$set.txt"
          mv "$ROOT/$name/calibration.yaml.tmp" "$ROOT/$name/calibration.yaml"
        fi
        process "$name" "$set" default
        campaign "$name" "$set" 500
      done
      ;;
    batchcal)  # the in-flight calibration of the default dataset by its own batch
      name=realistic-batchcal
      if [[ ! -f "$ROOT/$name/calibration.yaml" ]]; then
        process realistic nominal default
        "$LIMBNAV" batch --quiet --dataset "$ROOT/realistic" --images nominal \
          --config default --out "$ROOT/batchcal-out" > "$LOGS/batch-realistic-nominal.txt"
        mkdir -p "$ROOT/$name"
        cp "$ROOT/realistic/frames.csv" "$ROOT/realistic/scenario.yaml" "$ROOT/$name/"
        borrow_images "$name"
        cp "$ROOT/batchcal-out/calibration.yaml" "$ROOT/$name/calibration.yaml"
      fi
      for set in nominal overexposed; do
        process "$name" "$set" default
        campaign "$name" "$set" 500
      done
      ;;
    batchcal_terrain)  # batchcal with the batch's limb model (docs/batch.md, "The terrain along the limb")
      name=realistic-batchcal-terrain
      limbcal=$ROOT/realistic-limbcal-nominal/calibration.yaml
      if [[ ! -f "$ROOT/$name/calibration.yaml" ]]; then
        if [[ ! -f "$limbcal" ]]; then
          echo "knowledge_results: batchcal_terrain needs $limbcal (step calibrated)" >&2
          exit 2
        fi
        process realistic nominal default
        "$LIMBNAV" batch --quiet --dataset "$ROOT/realistic" --images nominal \
          --config default --calibration "$limbcal" --sun_offset --terrain_points \
          --out "$ROOT/batchcal-terrain-out" > "$LOGS/batch-realistic-nominal-terrain.txt"
        mkdir -p "$ROOT/$name"
        cp "$ROOT/realistic/frames.csv" "$ROOT/realistic/scenario.yaml" "$ROOT/$name/"
        borrow_images "$name"
        cp "$ROOT/batchcal-terrain-out/calibration.yaml" "$ROOT/$name/calibration.yaml"
      fi
      process "$name" nominal default
      campaign "$name" nominal 500
      ;;
    *) echo "knowledge_results: unknown step '$step' (main, budget, budget_world, budget_knowledge, calibrated, batchcal, batchcal_terrain)" >&2; exit 2 ;;
  esac
done
echo "knowledge_results: done; logs in $LOGS"
