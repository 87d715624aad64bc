#!/usr/bin/env bash
# Held-out tracking accuracy (docs/track.md §Evaluation): trains a body-frame HMM on three CMU
# trials and runs `duet eval track` on the fourth (18_01, and 19_01 the other way round) under the
# standard conditions (bodies other than the tracker's: stature, limb lengths and cone radii seeded per
# row; oblique, side-on near-horizontal, high and rear views; 2 % silhouette noise; the
# tracker's own body as one row), started from the frames themselves (no true first pose), at
# 10 × 256, seeds 1..SEEDS. Then the thesis's setting for comparison: the tracker's own body,
# the default camera, the true first frame (--conditions own --start truth).
# Needs `duet train hmm --frame body` (the tracker's prior must be in the body frame).
# Usage: scripts/eval-track.sh [BUILD_DIR] [OUT_DIR]; FRAMES=N tracks the first N frames of
# each trial (0 = all), SEEDS=K seeds (default 3), PARTICLES=N (default 256), EXTRA="FLAGS"
# more `eval track` flags for every run (e.g. EXTRA="--foot-weight 0"), SETTINGS the runs per
# trial and seed (default "standard:auto own:truth"), TRIALS the held-out trials (default
# "18_01:not18 19_01:not19": trial:model, models trained here on the other three trials;
# "20_04:not18 21_04:not19" tracks trials that neither model saw nor the table reports, for
# choosing a setting away from the held-out results).
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/duet-eval-track}
data=${DUET_DATA:-../shared/data}
frames=${FRAMES:-0}
seeds=${SEEDS:-3}
particles=${PARTICLES:-256}
read -r -a extra <<<"${EXTRA:-}"
settings=${SETTINGS:-standard:auto own:truth}
trials=${TRIALS:-18_01:not18 19_01:not19}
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

# REUSE_MODELS=1 keeps models already in OUT_DIR (runs that differ only in tracker flags).
if [[ ${REUSE_MODELS:-0} != 1 || ! -f $out/not18.json ]]; then
  train "$out/not18.json" 19_01 22_14 23_14
fi
if [[ ${REUSE_MODELS:-0} != 1 || ! -f $out/not19.json ]]; then
  train "$out/not19.json" 18_01 22_14 23_14
fi

for held in $trials; do
  trial=${held%%:*}
  model=${held##*:}
  for seed in $(seq 1 "$seeds"); do
    for setting in $settings; do
      conditions=${setting%%:*}
      start=${setting##*:}
      tag="$trial-$conditions-$start-10x$particles-seed$seed"
      # --drop-first 1 drops the BVH T-pose (frame 0 after resampling to the model's 30 fps).
      "$duet" eval track --motion "$data/cmu/$trial.bvh" --unit cmu --drop-first 1 \
        --model "$out/$model.json" --layers 10 --particles "$particles" --seed "$seed" \
        --frames "$frames" --conditions "$conditions" --start "$start" --json "${extra[@]}" \
        --plot "$out/plots-$tag" >"$out/$tag.json"
    done
  done
done

# Per condition: the mean over trials and seeds of the error and its split (README "Tracking
# accuracy"): the floor no search can beat, the pelvis's error, the pose's with the pelvis
# aligned.
python3 - "$out" <<'PY'
import glob, json, os, re, statistics, sys
rows = {}
for path in sorted(glob.glob(os.path.join(sys.argv[1], "*-seed*.json"))):
    tag = os.path.basename(path)
    trial, conditions, start = tag.split("-")[:3]
    for c in json.load(open(path))["conditions"]:
        key = (f"{c['name']} ({start} start)")
        r = rows.setdefault(key, {"error": [], "floor": [], "root": [], "pose": [], "trials": {}})
        r["error"].append(c["mean_error_mm"])
        r["floor"].append(c["floor_error_mm"])
        r["root"].append(c["root_error_mm"])
        r["pose"].append(c["pose_error_mm"])
        r["trials"].setdefault(trial, []).append(c["mean_error_mm"])
print("| condition | mean error | floor | root | pose | per trial |")
print("|---|---|---|---|---|---|")
for key, r in rows.items():
    per = ", ".join(f"{t}: {statistics.mean(v):.0f}" for t, v in r["trials"].items())
    print(f"| {key} | {statistics.mean(r['error']):.1f} mm | {statistics.mean(r['floor']):.1f} | "
          f"{statistics.mean(r['root']):.1f} | {statistics.mean(r['pose']):.1f} | {per} |")
PY
