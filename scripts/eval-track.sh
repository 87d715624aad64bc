#!/usr/bin/env bash
# Held-out tracking accuracy (issue #5, SPEC §5): trains a body-frame HMM on three CMU trials,
# evaluates `duet eval track` on the fourth (18_01, and 19_01 the other way round) at 10 × 128,
# 10 × 256 and 10 × 512, clean and with 2 % silhouette flip noise, seeds 1–3. Per-frame CSV and PNG plots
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
     for seed in 1 2 3; do
      tag="$trial-10x$particles-noise$noise-seed$seed"
      # --drop-first 1 drops the BVH T-pose (frame 0 after resampling to the model's 30 fps).
      "$duet" eval track --motion "$data/cmu/$trial.bvh" --unit cmu --drop-first 1 \
        --model "$out/$model.json" --layers 10 --particles "$particles" --noise "$noise" \
        --seed "$seed" --json --plot "$out/plots-$tag" >"$out/$tag.json"
      # Mean and median, then where the error comes from (README "Tracking accuracy"): the
      # floor no search can beat, the pelvis's error, the pose's error with the pelvis aligned.
      python3 - "$out/$tag.json" "$tag" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
m = j["motions"][0]
print(f"{sys.argv[2]}: mean {j['mean_error_mm']:.1f} median {j['median_error_mm']:.1f} mm; "
      f"floor {m['floor_error_mm']:.1f}, root {m['root_error_mm']:.1f}, "
      f"pose {m['pose_error_mm']:.1f} mm; the energy prefers the estimate to the floor in "
      f"{m['frames_energy_prefers_estimate']}/{m['frames']} frames")
EOF
     done
    done
  done
done

# The mean over the three seeds of every setting: one seed's figure moves by ±20 mm.
python3 - "$out" <<'EOF'
import glob, json, os, re, statistics, sys
by = {}
for path in sorted(glob.glob(os.path.join(sys.argv[1], "*-seed*.json"))):
    setting = re.sub(r"-seed\d+\.json$", "", os.path.basename(path))
    by.setdefault(setting, []).append(json.load(open(path))["mean_error_mm"])
for setting, values in by.items():
    print(f"{setting}: mean over {len(values)} seeds {statistics.mean(values):.1f} mm "
          f"(seeds: {', '.join(f'{v:.0f}' for v in values)})")
EOF
