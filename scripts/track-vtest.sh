#!/usr/bin/env bash
# The whole tracking chain on real footage: PETS 2009 S2.L1 View_001 (vtest.avi) with
# its Tsai calibration — Horprasert background from a temporal median, silhouettes, the annealed
# particle filter on the pedestrian standing left of the lamp post (--roi), an overlay video.
# Nothing it writes is committed. Usage: scripts/track-vtest.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/duet-track-vtest}
data=${DUET_DATA:-../shared/data}
duet="$build/duet"
mkdir -p "$out"
inputs=()
for t in 18_01 19_01 22_14 23_14; do inputs+=("$data/cmu/$t.bvh"); done
"$duet" train hmm --input "${inputs[@]}" --unit cmu --frame body --states 12 --energy 0.97 \
  --out "$out/model.json"
"$duet" track --video "$data/video/vtest.avi" \
  --camera "$data/calib/pets2009_view001/View_001.xml" --model "$out/model.json" \
  --background median --roi 215,195,110,135 --follow 0.35 --max-frames 30 --threads 2 \
  --overlay "$out/overlay.avi" --json --out "$out/pedestrian.csv"
