#!/usr/bin/env bash
# Leave-one-pair-out evaluation of the character's response (thesis §6.6; docs/decode.md):
# hhi shaking and waving (pairs 0–4), rocket and parachute (pairs 1–4), each pair of people held
# out in turn, and the CMU squats 22_14/23_14 trained on their first half and tested on the
# second; for several model configurations (below) and for `--select`, which chooses frame,
# covariance and dimensions by cross-validation inside the training pairs. Prints one table of
# mean errors (mm, frame-weighted over every held-out recording) with both baselines, the
# number of held-out recordings where each decoder beats both, and the median latency.
#
# Usage: scripts/eval-respond.sh [DUET_BINARY] [-- extra flags for `duet eval respond`]
#   DUET_DATA (default ../shared/data from the repository root) locates the data;
#   OUT_DIR (default a temporary folder) keeps every run's JSON.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
duet="${1:-$root/build/duet}"
shift || true
[[ "${1:-}" == "--" ]] && shift
extra=("$@")
data="${DUET_DATA:-$root/../shared/data}"
out="${OUT_DIR:-$(mktemp -d)}"
mkdir -p "$out"

# name → flags. "defaults": the command's defaults (the response model chosen on the training
# pairs alone: frame, states, synthesis, neighbours, lag); the others are the thesis's model
# (trellis synthesis) with the combinations earlier READMEs compared, and the older --select.
declare -A configs=(
  [defaults]=""
  [thesis-room-diag-7]="--synthesis trellis --frame room --states 12 --covariance diag --dims 7 --trellis thesis"
  [thesis-relative-7]="--synthesis trellis --frame relative --states 12 --covariance full --dims 7"
)
if [[ -n "${CONFIGS:-}" ]]; then  # e.g. CONFIGS=defaults: only those
  declare -A chosen=()
  for c in $CONFIGS; do chosen[$c]="${configs[$c]}"; done
  unset configs; declare -A configs=(); for c in "${!chosen[@]}"; do configs[$c]="${chosen[$c]}"; done
fi

run() {  # config name args…
  local config="$1" name="$2"
  shift 2
  # shellcheck disable=SC2086
  "$duet" eval respond "$@" ${configs[$config]} "${extra[@]}" --json \
    >"$out/$name.$config.json" 2>>"$out/stderr.txt"
}

[[ -n "${SUMMARY_ONLY:-}" ]] || for config in "${!configs[@]}"; do
  for action in shaking waving; do
    for p in 0 1 2 3 4; do
      run "$config" "$action-$p" --lenient --hhi "$data/hhi" --action "$action" --leave-out-pair "$p"
    done
  done
  for action in rocket parachute; do
    for p in 1 2 3 4; do
      run "$config" "$action-$p" --lenient --hhi "$data/hhi" --action "$action" --leave-out-pair "$p"
    done
  done
  run "$config" "squats-0" --split-pair "$data/cmu/22_14.bvh" "$data/cmu/23_14.bvh" --drop-first 1
done

python3 - "$out" <<'PY'
import collections, glob, json, os, statistics, sys
out = sys.argv[1]
decoders = ["standard", "windowed", "online", "online_cap2"]
baselines = ["mean_pose", "nearest_neighbour", "knn_mean"]
names = decoders + baselines
rows = {}
for path in sorted(glob.glob(os.path.join(out, "*.json"))):
    name, config, _ = os.path.basename(path).split(".")
    action = name.rsplit("-", 1)[0]
    result = json.load(open(path))
    acc = rows.setdefault((action, config), {"sum": dict.fromkeys(names, 0.0), "frames": 0,
                                             "split": {n: [0.0, 0.0, 0.0] for n in names},
                                             "paths": True, "pairs": 0, "latency": [],
                                             "beats": dict.fromkeys(decoders, 0),
                                             "beats_knn": dict.fromkeys(decoders, 0),
                                             "chosen": collections.Counter()})
    if result.get("selection"):
        acc["chosen"][result["selection"]["chosen"]] += 1
    for pair in result["test_pairs"]:
        curves = {d: pair["decoders"][d] for d in decoders}
        curves.update(pair["baselines"])
        for n in names:
            acc["sum"][n] += sum(curves[n]["per_frame_error_mm"])
            sp = curves[n]["split"]
            for i, key in enumerate(["placement_mm", "pose_mm", "lag_frames"]):
                acc["split"][n][i] += sp[key] * pair["frames"]
        best_baseline = min(curves["mean_pose"]["mean_error_mm"],
                            curves["nearest_neighbour"]["mean_error_mm"])
        for n in decoders:
            acc["beats"][n] += curves[n]["mean_error_mm"] < best_baseline
            acc["beats_knn"][n] += curves[n]["mean_error_mm"] < curves["knn_mean"]["mean_error_mm"]
        acc["latency"].append(pair["decoders"]["online"]["latency_frames"]["median"])
        acc["frames"] += pair["frames"]
        acc["pairs"] += 1
        acc["paths"] = acc["paths"] and pair["online_path_equals_offline"]
print(f"{'action':<10} {'config':<19} " + " ".join(f"{n:>11}" for n in names)
      + "  beats-both   beats-knn   online latency")
for key in sorted(rows):
    acc = rows[key]
    mean = {n: acc["sum"][n] / acc["frames"] for n in names}
    best = min(mean["mean_pose"], mean["nearest_neighbour"])
    marks = {n: ("*" if mean[n] < best else " ") for n in decoders}
    beats = "/".join(str(acc["beats"][n]) for n in decoders)
    beats_knn = "/".join(str(acc["beats_knn"][n]) for n in decoders)
    print(f"{key[0]:<10} {key[1]:<19} "
          + " ".join(f"{mean[n]:>10.1f}{marks.get(n, ' ')}" for n in names)
          + f"  {beats} of {acc['pairs']:<3}  {beats_knn:<10}"
          + f"  {statistics.median(acc['latency']):.0f} frames")
    frames = acc["frames"]
    split = {n: "/".join(f"{v / frames:.0f}" for v in acc["split"][n]) for n in names}
    print(f"{'':<10} {'  placement/pose/lag':<19} " + " ".join(f"{split[n]:>11}" for n in names))
    if acc["chosen"]:
        print(f"{'':<10} {'':<19} chosen: "
              + ", ".join(f"{c} ×{k}" for c, k in acc["chosen"].most_common()))
print(f"\n(mean error in mm over all held-out frames; * = below both the mean-pose and the "
      f"nearest-neighbour baseline pooled; beats-both: held-out recordings where "
      f"standard/windowed/online/online_cap2 beat both; beats-knn: where they beat the k-nearest "
      f"mean; online latency: median over recordings of the uncapped online decoder's median "
      f"latency; JSON in {out})")
PY
