#!/usr/bin/env bash
# Does a broader pose prior help the tracker? The held-out runs of scripts/eval-track.sh
# (18_01 and 19_01, each tracked with an HMM trained without it) repeated with one prior per
# PRIORS entry, all in the same run, and one table of the error split (floor, root, pose) per
# condition and prior:
#   cmu           the CMU trials' own joints (what scripts/eval-track.sh trains)
#   cmu-vertices  the same trials as body-model vertices (train hmm --vertices)
#   bandai1       those trials plus the 174 takes of bandai/dataset-1 (vertices)
#   bandai        those trials plus all 349 Bandai Namco takes (vertices)
#   bandai-walk   those trials plus the Bandai walk takes only (dataset-1 walk*, dataset-2)
# A name ending in -dN (bandai1-d5) keeps exactly N PCA dimensions instead of 97 % energy.
# Usage: scripts/eval-track-prior.sh [BUILD_DIR] [OUT_DIR]; FRAMES (default 60), SEEDS (default
# 1), PARTICLES (default 256), PRIORS (default "cmu cmu-vertices bandai1 bandai"), as in
# scripts/eval-track.sh.
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/duet-eval-track-prior}
data=${DUET_DATA:-../shared/data}
frames=${FRAMES:-60}
seeds=${SEEDS:-1}
particles=${PARTICLES:-256}
priors=${PRIORS:-cmu cmu-vertices bandai1 bandai}
duet="$build/duet"
mkdir -p "$out"

train() {  # train PRIOR MODEL TRIAL…
  local prior=$1 model=$2
  shift 2
  local inputs=() extra=() space=(--energy 0.97)
  for t in "$@"; do inputs+=("$data/cmu/$t.bvh"); done
  if [[ $prior =~ ^(.*)-d([0-9]+)$ ]]; then
    prior=${BASH_REMATCH[1]}
    space=(--dims "${BASH_REMATCH[2]}")
  fi
  case $prior in
    cmu) extra=(--unit cmu) ;;
    cmu-vertices) extra=(--unit cmu --vertices) ;;
    # No --unit: it would apply to every input; CMU's and Bandai's units are both inferred.
    bandai1) inputs+=("$data"/bandai/dataset-1/*.bvh) ;;
    bandai) inputs+=("$data"/bandai/dataset-1/*.bvh "$data"/bandai/dataset-2/*.bvh) ;;
    bandai-walk) inputs+=("$data"/bandai/dataset-1/*_walk*.bvh "$data"/bandai/dataset-2/*.bvh) ;;
    *)
      echo "unknown prior $prior" >&2
      exit 2
      ;;
  esac
  "$duet" train hmm --input "${inputs[@]}" "${extra[@]}" --frame body --states 12 \
    "${space[@]}" --out "$model" --json 2>/dev/null >"$model.train.json"
}

for prior in $priors; do
  train "$prior" "$out/$prior-not18.json" 19_01 22_14 23_14
  train "$prior" "$out/$prior-not19.json" 18_01 22_14 23_14
  for held in 18_01:not18 19_01:not19; do
    trial=${held%%:*}
    model=$out/$prior-${held##*:}.json
    for seed in $(seq 1 "$seeds"); do
      for setting in standard:auto own:truth; do
        conditions=${setting%%:*}
        start=${setting##*:}
        "$duet" eval track --motion "$data/cmu/$trial.bvh" --unit cmu --drop-first 1 \
          --model "$model" --layers 10 --particles "$particles" --seed "$seed" \
          --frames "$frames" --conditions "$conditions" --start "$start" --json \
          >"$out/$prior~$trial~$conditions~$start~seed$seed.json"
      done
    done
  done
done

python3 - "$out" $priors <<'PY'
import glob, json, os, statistics, sys
out, priors = sys.argv[1], sys.argv[2:]
# "wrong body preferred": the share of frames whose estimate has a lower image energy than the
# floor's state (the likelihood, not the search, is at fault there).
print("| condition | prior | PCA dims | mean error | floor | root | pose | wrong body preferred | per trial |")
print("|---|---|---|---|---|---|---|---|---|")
rows = {}
for prior in priors:
    dims = sorted({json.load(open(p)).get("dims", "?")
                   for p in glob.glob(os.path.join(out, f"{prior}-not*.json.train.json"))})
    for path in sorted(glob.glob(os.path.join(out, f"{prior}~*.json"))):
        _, trial, _, start, _ = os.path.basename(path)[:-5].split("~")
        for c in json.load(open(path))["conditions"]:
            r = rows.setdefault((f"{c['name']} ({start} start)", prior),
                                {"dims": dims, "e": [], "f": [], "r": [], "p": [], "w": [], "t": {}})
            r["e"].append(c["mean_error_mm"])
            r["f"].append(c["floor_error_mm"])
            r["r"].append(c["root_error_mm"])
            r["p"].append(c["pose_error_mm"])
            r["t"].setdefault(trial, []).append(c["mean_error_mm"])
            for mo in c["motions"]:
                r["w"].append(100.0 * mo["frames_energy_prefers_estimate"] / mo["frames"])
m = statistics.mean
for (cond, prior), r in sorted(rows.items(), key=lambda kv: (kv[0][0], priors.index(kv[0][1]))):
    per = ", ".join(f"{t}: {m(v):.0f}" for t, v in r["t"].items())
    print(f"| {cond} | {prior} | {'/'.join(map(str, r['dims']))} | {m(r['e']):.1f} | "
          f"{m(r['f']):.1f} | {m(r['r']):.1f} | {m(r['p']):.1f} | {m(r['w']):.0f} % | {per} |")
for prior in priors:
    keys = [k for k in rows if k[1] == prior and "auto" in k[0]]
    if keys:
        print(f"all standard conditions (auto start), {prior}: "
              f"mean {m(m(rows[k]['e']) for k in keys):.1f}, floor {m(m(rows[k]['f']) for k in keys):.1f}, "
              f"root {m(m(rows[k]['r']) for k in keys):.1f}, pose {m(m(rows[k]['p']) for k in keys):.1f}")
PY
