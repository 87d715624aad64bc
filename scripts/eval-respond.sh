#!/usr/bin/env bash
# Leave-one-pair-out evaluation of the character's response (issue #4, SPEC §6 "Accuracy"):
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

# name → flags. "defaults": the command's defaults (room frame, full covariance, 90 % energy,
# dp trellis); the others are the combinations the README compares.
declare -A configs=(
  [defaults]=""
  [room-diag-7]="--covariance diag --dims 7"
  [room-diag-7-thesis]="--covariance diag --dims 7 --trellis thesis"
  [room-full-7]="--dims 7"
  [relative-whole-7]="--frame relative --heading-frames 100000 --dims 7"
  [select]="--select"
)

run() {  # config name args…
  local config="$1" name="$2"
  shift 2
  # shellcheck disable=SC2086
  "$duet" eval respond "$@" ${configs[$config]} "${extra[@]}" --json \
    >"$out/$name.$config.json" 2>>"$out/stderr.txt"
}

for config in "${!configs[@]}"; do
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
  # One recording: nothing to cross-validate over.
  [[ "$config" == select ]] && continue
  run "$config" "squats-0" --split-pair "$data/cmu/22_14.bvh" "$data/cmu/23_14.bvh" --drop-first 1
done

python3 - "$out" <<'PY'
import collections, glob, json, os, statistics, sys
out = sys.argv[1]
names = ["standard", "windowed", "online", "online_cap2", "mean_pose", "nearest_neighbour"]
rows = {}
for path in sorted(glob.glob(os.path.join(out, "*.json"))):
    name, config, _ = os.path.basename(path).split(".")
    action = name.rsplit("-", 1)[0]
    result = json.load(open(path))
    acc = rows.setdefault((action, config), {"sum": dict.fromkeys(names, 0.0), "frames": 0,
                                             "paths": True, "pairs": 0, "latency": [],
                                             "beats": dict.fromkeys(names[:4], 0),
                                             "chosen": collections.Counter()})
    if result.get("selection"):
        acc["chosen"][result["selection"]["chosen"]] += 1
    for pair in result["test_pairs"]:
        curves = {d: pair["decoders"][d] for d in names[:4]}
        curves.update(pair["baselines"])
        for n in names:
            acc["sum"][n] += sum(curves[n]["per_frame_error_mm"])
        best_baseline = min(curves["mean_pose"]["mean_error_mm"],
                            curves["nearest_neighbour"]["mean_error_mm"])
        for n in names[:4]:
            acc["beats"][n] += curves[n]["mean_error_mm"] < best_baseline
        acc["latency"].append(pair["decoders"]["online"]["latency_frames"]["median"])
        acc["frames"] += pair["frames"]
        acc["pairs"] += 1
        acc["paths"] = acc["paths"] and pair["online_path_equals_offline"]
print(f"{'action':<10} {'config':<19} " + " ".join(f"{n:>11}" for n in names)
      + "  beats-both   online=offline  online latency")
for key in sorted(rows):
    acc = rows[key]
    mean = {n: acc["sum"][n] / acc["frames"] for n in names}
    best = min(mean["mean_pose"], mean["nearest_neighbour"])
    marks = {n: ("*" if mean[n] < best else " ") for n in names[:4]}
    beats = "/".join(str(acc["beats"][n]) for n in names[:4])
    print(f"{key[0]:<10} {key[1]:<19} "
          + " ".join(f"{mean[n]:>10.1f}{marks.get(n, ' ')}" for n in names)
          + f"  {beats} of {acc['pairs']:<3}  {'yes' if acc['paths'] else 'NO ':<14}"
          + f"  {statistics.median(acc['latency']):.0f} frames")
    if acc["chosen"]:
        print(f"{'':<10} {'':<19} chosen: "
              + ", ".join(f"{c} ×{k}" for c, k in acc["chosen"].most_common()))
print(f"\n(mean error in mm over all held-out frames; * = below both baselines pooled; "
      f"beats-both: held-out recordings where standard/windowed/online/online_cap2 beat both "
      f"baselines; online latency: median over recordings of the uncapped online decoder's "
      f"median latency; JSON in {out})")
PY
