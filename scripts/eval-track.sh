#!/usr/bin/env bash
# Held-out tracking accuracy (issue #5, SPEC §5): trains a body-frame HMM on three CMU trials,
# evaluates `duet eval track` on the fourth (18_01, and 19_01 the other way round) at 10 × 128,
# 10 × 256 and 10 × 512, clean and with 2 % silhouette flip noise. Per-frame CSV and PNG plots
# land in $OUT/plots-<setting>/. Needs `duet train hmm --frame body` (the tracker's prior must
# be in the body frame). Usage: scripts/eval-track.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/duet-eval-track}
data=${DUET_DATA:-../shared/data}
duet="$build/duet"
mkdir -p "$out"

train() {  # train MODEL TRIAL…
  local model=$1
  shift
  local inputs=()
  for t in "$@"; do inputs+=("$data/cmu/$t.bvh"); done
  # --energy 0.97: at the default 90 % the pooled walk + squat trials keep only 2 components,
  # too few to draw a walking pose.
  "$duet" train hmm --input "${inputs[@]}" --unit cmu --frame body --states 12 --energy 0.97 \
    --out "$model"
}

train "$out/not18.json" 19_01 22_14 23_14
train "$out/not19.json" 18_01 22_14 23_14

for held in 18_01:not18 19_01:not19; do
  trial=${held%%:*}
  model=${held##*:}
  for particles in 128 256 512; do
    for noise in 0 0.02; do
      tag="$trial-10x$particles-noise$noise"
      # --drop-first 1 drops the BVH T-pose (frame 0 after resampling to the model's 30 fps).
      "$duet" eval track --motion "$data/cmu/$trial.bvh" --unit cmu --drop-first 1 \
        --model "$out/$model.json" --layers 10 --particles "$particles" --noise "$noise" \
        --seed 1 --json --plot "$out/plots-$tag" >"$out/$tag.json"
      echo "$tag: $(grep -E '"(mean|median)_error_mm"' "$out/$tag.json" | tail -2 | tr -d '\n ')"
    done
  done
done
