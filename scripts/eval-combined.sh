#!/usr/bin/env bash
# Normal vs combined HMM on held-out motion (thesis §7.5, Figs.
# 7.12–7.23). CMU handshake: the splits come from `duet split` on the pair 18_01/19_01 (a dual
# model of the pair, its standard-minus-windowed error curve), the combined HMM is trained on one
# person and held-out log-likelihood and tracking error (synthetic frames, every frame, 10 × 256,
# from the true first frame) measured on the other — both ways round. hhi handshakes: splits from
# `duet split` on one recording, log-likelihood only on another pair's recording (the hhi joints
# are upper body only, so the tracker's evaluation camera has no pelvis to aim at).
# JSON and plots land in $OUT. Usage: scripts/eval-combined.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/duet-eval-combined}
data=${DUET_DATA:-../shared/data}
duet="$build/duet"
mkdir -p "$out"
cmu=(--unit cmu --drop-first 1)

"$duet" train dual --pair "$data/cmu/18_01.bvh" "$data/cmu/19_01.bvh" "${cmu[@]}" --states 8 \
  --seed 1 --out "$out/cmu-dual.duet" >/dev/null
splits=$("$duet" split --model "$out/cmu-dual.duet" --pair "$data/cmu/18_01.bvh" \
  "$data/cmu/19_01.bvh" "${cmu[@]}" --json --plot "$out/cmu-split" |
  python3 -c 'import json,sys; print(",".join(map(str, json.load(sys.stdin)["splits"])))')
echo "CMU 18_01/19_01 splits: $splits"

summary() {  # summary FILE: the overall numbers of one evaluation
  python3 - "$1" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
ll = j["log_likelihood"]
print(f"  states {j['states']} = {'+'.join(map(str, j['states_per_part']))}, splits {j['splits']}")
print(f"  LL/frame normal {ll['normal_mean_log_likelihood']:.4g}, combined "
      f"{ll['combined_mean_log_likelihood']:.4g} (median {ll['normal_median_log_likelihood']:.4g}, "
      f"{ll['combined_median_log_likelihood']:.4g}); combined better in "
      f"{ll['frames_combined_better']}/{ll['frames']} frames")
t = j["tracking"]
if t:
    print(f"  tracking mean (median) normal {t['normal_mean_error_mm']:.1f} "
          f"({t['normal_median_error_mm']:.1f}) mm, combined {t['combined_mean_error_mm']:.1f} "
          f"({t['combined_median_error_mm']:.1f}) mm; combined better in "
          f"{t['frames_combined_better']}/{t['frames']} frames "
          f"(all: {t['combined_better_in_all_frames']})")
EOF
}

for run in 18_01:19_01 19_01:18_01; do
  train=${run%%:*}
  test=${run##*:}
  for states in bic 4,6,2; do  # 12 given states as the README's tracking HMM
    tag="cmu-train$train-test$test-$states"
    if [ "$states" = bic ]; then choice=(--bic); else choice=(--states-per-part "$states"); fi
    # --energy 0.97 as scripts/eval-track.sh: the tracker needs enough components for a walk.
    "$duet" eval combined --train "$data/cmu/$train.bvh" --test "$data/cmu/$test.bvh" \
      "${cmu[@]}" --split "$splits" "${choice[@]}" --energy 0.97 --track-frames 0 --layers 10 \
      --particles 256 --seed 1 --json --plot "$out/plots-$tag" >"$out/$tag.json" 2>/dev/null
    echo "$tag:"
    summary "$out/$tag.json"
  done
done

hhi="$data/hhi/shaking"
"$duet" train dual --pair "$hhi/pair_2_rec_0_user_1.txt" "$hhi/pair_2_rec_0_user_2.txt" \
  --states 12 --seed 1 --out "$out/hhi-dual.duet" >/dev/null 2>&1
splits=$("$duet" split --model "$out/hhi-dual.duet" --pair "$hhi/pair_2_rec_0_user_1.txt" \
  "$hhi/pair_2_rec_0_user_2.txt" --json --plot "$out/hhi-split" 2>/dev/null |
  python3 -c 'import json,sys; print(",".join(map(str, json.load(sys.stdin)["splits"])))')
echo "hhi shaking pair 2 rec 0 splits: $splits"
for states in bic 3,3,3,3; do
  tag="hhi-shaking-train2-test3-$states"
  if [ "$states" = bic ]; then choice=(--bic); else choice=(--states-per-part "$states"); fi
  "$duet" eval combined --train "$hhi/pair_2_rec_0_user_1.txt" \
    --test "$hhi/pair_3_rec_0_user_1.txt" "$hhi/pair_2_rec_1_user_1.txt" --split "$splits" \
    "${choice[@]}" --no-track --seed 1 --json --plot "$out/plots-$tag" >"$out/$tag.json" 2>/dev/null
  echo "$tag:"
  summary "$out/$tag.json"
done
