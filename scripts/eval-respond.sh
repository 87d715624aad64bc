#!/usr/bin/env bash
# Leave-one-pair-out evaluation of the character's response (issue #4, SPEC §6 "Accuracy"):
# hhi shaking (pairs 0–4), rocket and parachute (pairs 1–4), each pair of people held out in
# turn, and the CMU squats 22_14/23_14 trained on their first half and tested on the second;
# for room vs relative frame and thesis vs dp trellis. Prints one table of mean errors (mm,
# frame-weighted over every held-out recording) with both baselines.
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

run() {  # name frame trellis args…
  local name="$1" frame="$2" trellis="$3"
  shift 3
  "$duet" eval respond "$@" --frame "$frame" --trellis "$trellis" "${extra[@]}" --json \
    >"$out/$name.$frame.$trellis.json" 2>>"$out/stderr.txt"
}

for frame in room relative; do
  for trellis in thesis dp; do
    for p in 0 1 2 3 4; do
      run "shaking-$p" "$frame" "$trellis" --lenient --hhi "$data/hhi" --action shaking --leave-out-pair "$p"
    done
    for action in rocket parachute; do
      for p in 1 2 3 4; do
        run "$action-$p" "$frame" "$trellis" --lenient --hhi "$data/hhi" --action "$action" \
          --leave-out-pair "$p"
      done
    done
    run "squats-0" "$frame" "$trellis" --split-pair "$data/cmu/22_14.bvh" "$data/cmu/23_14.bvh" \
      --drop-first 1
  done
done

python3 - "$out" <<'PY'
import glob, json, os, sys
out = sys.argv[1]
names = ["standard", "windowed", "online", "online_cap2", "mean_pose", "nearest_neighbour"]
rows = {}
for path in sorted(glob.glob(os.path.join(out, "*.json"))):
    name, frame, trellis, _ = os.path.basename(path).split(".")
    action = name.rsplit("-", 1)[0]
    result = json.load(open(path))
    acc = rows.setdefault((action, frame, trellis), {"sum": dict.fromkeys(names, 0.0),
                                                      "frames": 0, "paths": True, "pairs": 0,
                                                      "beats": dict.fromkeys(names[:4], 0)})
    for pair in result["test_pairs"]:
        curves = {d: pair["decoders"][d] for d in names[:4]}
        curves.update(pair["baselines"])
        for n in names:
            acc["sum"][n] += sum(curves[n]["per_frame_error_mm"])
        best_baseline = min(curves["mean_pose"]["mean_error_mm"],
                            curves["nearest_neighbour"]["mean_error_mm"])
        for n in names[:4]:
            acc["beats"][n] += curves[n]["mean_error_mm"] < best_baseline
        acc["frames"] += pair["frames"]
        acc["pairs"] += 1
        acc["paths"] = acc["paths"] and pair["online_path_equals_offline"]
print(f"{'action':<10} {'frame':<9} {'trellis':<7} " + " ".join(f"{n:>17}" for n in names)
      + "  beats-both  online=offline")
for key in sorted(rows):
    acc = rows[key]
    mean = {n: acc["sum"][n] / acc["frames"] for n in names}
    beats = "/".join(str(acc["beats"][n]) for n in names[:4])
    print(f"{key[0]:<10} {key[1]:<9} {key[2]:<7} " + " ".join(f"{mean[n]:>17.1f}" for n in names)
          + f"  {beats} of {acc['pairs']:<3}  {'yes' if acc['paths'] else 'NO'}")
print(f"\n(mean error in mm over all held-out frames; beats-both: held-out recordings where "
      f"standard/windowed/online/online_cap2 beat both baselines; JSON in {out})")
PY
