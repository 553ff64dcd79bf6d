#!/usr/bin/env bash
# Issue 13: tuning on some replicas of the default scenario, evaluation on
# others, with the replica lists of calibration/tuning/filter_tuning.yaml
# (docs/filter.md "Tuning without the evaluation's truth", docs/results.md
# "Statistics over independent datasets"). Steps, run in this order:
#   tune_data   simulate the tuning replicas (ROOT/rN; every 8th frame, FRAMES)
#               and their exact-knowledge variants ROOT/rN-exact (no render:
#               the images of rN, with the camera, attitude and sensor model
#               known exactly), processed with --evaluate
#   limbcal     the nominal limb chain's radius bias and Sun offset measured
#               against the truth of the tuning replicas' exact variants
#               (scripts/limb_bias_calibration.py), written into a copy of
#               each dataset's own pre-flight calibration: ROOT/rN-cal
#   tune        the filter's settings compared on the tuning replicas
#               (montecarlo --datasets, TUNING_SETTINGS below); table in
#               ROOT/tuning.md
#   eval_data   simulate the evaluation replicas
#   evaluate    once, with the frozen tuning (the tuning file's frozen flags):
#               montecarlo --datasets over the evaluation replicas, nominal
#               (rN-cal: the limb calibration) and over-exposed (rN: the
#               pre-flight file); ROOT/eval-<set>/summary.json and report.md
#   bash scripts/statistics_results.sh ROOT STEP [STEP ...]
set -euo pipefail
cd "$(dirname "$0")/.."
LIMBNAV=${LIMBNAV:-build/apps/limbnav}
ROOT=${1:?usage: statistics_results.sh ROOT STEP [STEP ...]}
shift
mkdir -p "$ROOT/logs"
LOGS=$ROOT/logs
TUNING_FILE=calibration/tuning/filter_tuning.yaml
# The frames rendered and measured: every 8th of the 865 (40 min cadence,
# 109 frames), so that a realistic dataset costs an eighth of a full render
# (about 2 CPU minutes instead of 15) and ten of them fit in the session's
# budget; the filter propagates across the frames between.
FRAMES=${FRAMES:-$(seq -s, 0 8 864)}

field() {  # SECTION KEY: a value or list of the tuning file
  /usr/bin/python3 - "$TUNING_FILE" "$1" "$2" <<'PY'
import re, sys
path, section, key = sys.argv[1:4]
current = None
for line in open(path):
    line = line.split("#")[0].rstrip()
    if not line:
        continue
    if not line.startswith(" "):
        current = line.rstrip(":")
        continue
    k, _, v = line.strip().partition(":")
    if current == section and k == key:
        print(" ".join(re.findall(r"[0-9]+", v)))
        sys.exit(0)
sys.exit(f"statistics_results: {path}: no {section}.{key}")
PY
}
frozen() {  # SET: the frozen montecarlo flags of the tuning file
  /usr/bin/python3 - "$TUNING_FILE" "$1" <<'PY'
import re, sys
path, key = sys.argv[1:3]
section = None
for line in open(path):
    if line.strip().startswith("#") or not line.strip():
        continue
    if not line.startswith(" "):
        section = line.split(":")[0]
        continue
    m = re.match(r'\s+(\w+):\s*"(.*)"', line)
    if section == "frozen" and m and m.group(1) == key:
        print(m.group(2))
        sys.exit(0)
sys.exit(f"statistics_results: {path}: no frozen.{key}")
PY
}
read -r -a TUNE <<< "$(field tuning campaign_replicas)"
read -r -a EVAL <<< "$(field evaluation replicas)"
TUNE_RUNS=$(field tuning draws_per_dataset)
TUNE_SEED=$(field tuning campaign_seed)
EVAL_RUNS=$(field evaluation draws_per_dataset)
EVAL_SEED=$(field evaluation campaign_seed)

source scripts/borrow_images.sh
borrow_images() {  # NAME FROM: the images and STR outputs of FROM
  borrow_images_into "$ROOT" "$1" "$2"
}

process() {  # NAME SET [--evaluate]: the default chain on FRAMES
  local name=$1 set=$2; shift 2
  [[ -f "$ROOT/$name/results/$set-default/measurements.csv" ]] && return
  echo "statistics_results: process $name $set"
  "$LIMBNAV" process --quiet --dataset "$ROOT/$name" --images "$set" \
    --config default --frames "$FRAMES" "$@" > "$LOGS/process-$name-$set.txt"
}

with_limbcal() {  # N: ROOT/rN-cal, rN with the limb calibration of the tuning
  local n=$1 dir=$ROOT/r$1-cal exact=()
  [[ -f "$dir/calibration.yaml" ]] && return
  for t in "${TUNE[@]}"; do exact+=("$ROOT/r$t-exact"); done
  mkdir -p "$dir"
  cp "$ROOT/r$n/frames.csv" "$ROOT/r$n/scenario.yaml" "$dir/"
  borrow_images "r$n-cal" "r$n"
  /usr/bin/python3 scripts/limb_bias_calibration.py "$(IFS=,; echo "${exact[*]}")" nominal \
    "$ROOT/r$n/calibration.yaml" > "$dir/calibration.yaml.tmp" 2> "$LOGS/limbcal-r$n.txt"
  mv "$dir/calibration.yaml.tmp" "$dir/calibration.yaml"
}

datasets_list() {  # SUFFIX N...: ROOT/rN<SUFFIX>,...
  local suffix=$1 out=(); shift
  for n in "$@"; do out+=("$ROOT/r$n$suffix"); done
  (IFS=,; echo "${out[*]}")
}

campaign() {  # OUT SET SEED RUNS DATASETS [FLAGS...]
  local out=$1 set=$2 seed=$3 runs=$4 list=$5; shift 5
  [[ -f "$out/summary.json" ]] && return
  echo "statistics_results: montecarlo $out $*"
  "$LIMBNAV" montecarlo --quiet --datasets "$list" --images "$set" --config default \
    --runs "$runs" --seed "$seed" --threads 2 --out "$out" "$@" > "$LOGS/$(basename "$out").txt"
}

simulate_replicas() {  # N...: ROOT/rN, `limbnav simulate --replica N`, its
  # frames FRAMES rendered, unless it exists already (ROOT/r0 may be a link
  # to the default dataset, ROOT/r101 a full render); then both image sets
  # processed with the default chain on FRAMES.
  for n in "$@"; do
    if [[ ! -f "$ROOT/r$n/frames.csv" ]]; then
      echo "statistics_results: simulate r$n"
      "$LIMBNAV" simulate --quiet --replica "$n" --str --frames "$FRAMES" \
        --out "$ROOT/r$n" > "$LOGS/simulate-r$n.txt"
    fi
    for set in nominal overexposed; do process "r$n" "$set"; done
  done
}

budget() {  # the consider sigmas of the tuning, from the tuning replicas only:
  # CR: the limb calibration's spread (its log) and the pre-flight focal
  #     length's 1 sigma (1 px of 2903 px) as a radius error of a 90 px limb,
  #     in quadrature;
  # CS: the Sun offset's spread;
  # OR: the RMS over the tuning replicas of the over-exposed chain's radius
  #     error with their pre-flight files (rN/results/overexposed-default/
  #     evaluation.csv), which the limb calibration cannot remove (it is each
  #     dataset's own sensor-model error).
  local logs=() evals=()
  for n in "${TUNE[@]}"; do
    logs+=("$LOGS/limbcal-r$n.txt"); evals+=("$ROOT/r$n/results/overexposed-default/evaluation.csv")
  done
  /usr/bin/python3 - "${#logs[@]}" "${logs[@]}" "${evals[@]}" <<'PY'
import csv, math, re, sys
k = int(sys.argv[1]); logs, evals = sys.argv[2:2 + k], sys.argv[2 + k:]
text = open(logs[0]).read()  # every replica's file pools the same tuning datasets
spread, sun_spread = map(float, re.search(r"12 h means ([0-9.]+), ([0-9.]+) px", text).groups())
focal = 90.0 * 1.0 / 2903.0
errors = []
for path in evals:
    for r in csv.DictReader(open(path)):
        v = r["estimate_radius_error_px"]
        if r["status"] == "ok" and v not in ("", "nan"):
            errors.append(float(v))
rms = math.sqrt(sum(e * e for e in errors) / len(errors))
print(f"{math.hypot(spread, focal):.3f} {sun_spread:.3f} {rms:.2f}")
PY
}

for step in "$@"; do
  case "$step" in
    tune_data)
      simulate_replicas "${TUNE[@]}"
      for n in "${TUNE[@]}"; do
        if [[ ! -f "$ROOT/r$n-exact/frames.csv" ]]; then
          "$LIMBNAV" simulate --quiet --replica "$n" --ideal camera,attitude,sensor_model \
            --norender --out "$ROOT/r$n-exact" > "$LOGS/simulate-r$n-exact.txt"
        fi
        borrow_images "r$n-exact" "r$n"
        for set in nominal overexposed; do process "r$n-exact" "$set" --evaluate; done
        # The over-exposed radius error with the pre-flight file, for budget.
        if [[ ! -f "$ROOT/r$n/results/overexposed-default/evaluation.csv" ]]; then
          rm -rf "$ROOT/r$n/results/overexposed-default"
          process "r$n" overexposed --evaluate
        fi
      done
      ;;
    limbcal)
      for n in "${TUNE[@]}"; do with_limbcal "$n"; process "r$n-cal" nominal; done
      ;;
    tune)  # the settings compared; the choice rule is in docs/filter.md
      read -r CR CS OR <<< "$(budget)"
      [[ -n "$OR" ]] || { echo "statistics_results: no budget (run tune_data and limbcal first)" >&2; exit 1; }
      echo "statistics_results: budget: consider radius $CR px, Sun offset $CS px; over-exposed radius $OR px" \
        | tee "$ROOT/tuning-budget.txt"
      C=(--consider_radius_bias_px "$CR" --consider_sun_offset_px "$CS")
      E=(--estimate_radius_bias on)
      O=(--consider_radius_bias_px "$OR" --consider_sun_offset_px 0)
      tune_nominal=(
        "configuration|"
        "budget|${C[*]}"
        "budget-tau6h|${C[*]} --bias_tau_h 6"
        "budget-tau24h|${C[*]} --bias_tau_h 24"
        "estimate|${E[*]} ${C[*]}"
        "estimate-tau24h|${E[*]} ${C[*]} --bias_tau_h 24"
      )
      tune_overexposed=(
        "configuration|"
        "estimate|${E[*]} ${O[*]}"
        "estimate-tau6h|${E[*]} ${O[*]} --bias_tau_h 6"
        "estimate-tau24h|${E[*]} ${O[*]} --bias_tau_h 24"
      )
      for set in nominal overexposed; do
        suffix=""; [[ $set == nominal ]] && suffix=-cal
        declare -n settings="tune_$set"
        for s in "${settings[@]}"; do
          name=${s%%|*}; read -r -a flags <<< "${s#*|}"
          campaign "$ROOT/tune-$set-$name" "$set" "$TUNE_SEED" "$TUNE_RUNS" \
            "$(datasets_list "$suffix" "${TUNE[@]}")" "${flags[@]}"
        done
      done
      ;;
    eval_data)
      simulate_replicas "${EVAL[@]}"
      ;;
    evaluate)
      for n in "${EVAL[@]}"; do with_limbcal "$n"; process "r$n-cal" nominal; done
      read -r -a fn <<< "$(frozen nominal)"
      read -r -a fo <<< "$(frozen overexposed)"
      campaign "$ROOT/eval-nominal" nominal "$EVAL_SEED" "$EVAL_RUNS" \
        "$(datasets_list -cal "${EVAL[@]}")" "${fn[@]}"
      campaign "$ROOT/eval-overexposed" overexposed "$EVAL_SEED" "$EVAL_RUNS" \
        "$(datasets_list "" "${EVAL[@]}")" "${fo[@]}"
      # The same evaluation with the configuration's filter (tuned on
      # replica 0's truth before issue 13), for comparison.
      campaign "$ROOT/eval-nominal-configuration" nominal "$EVAL_SEED" "$EVAL_RUNS" \
        "$(datasets_list -cal "${EVAL[@]}")"
      campaign "$ROOT/eval-overexposed-configuration" overexposed "$EVAL_SEED" "$EVAL_RUNS" \
        "$(datasets_list "" "${EVAL[@]}")"
      ;;
    *) echo "statistics_results: unknown step '$step'" >&2; exit 2 ;;
  esac
done
