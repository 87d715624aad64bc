#!/usr/bin/env bash
# The tracker on real video, scored: the HMM trained on the four shared CMU trials at the
# footage's true 7 frames/s, then every annotated person of PETS 2009 S2.L1 View_001
# (pets2009-gt/gt-dev.txt) tracked from their first box over their whole stay with `duet eval
# track`'s defaults, and the table printed. Nothing it writes is committed.
# Usage: scripts/eval-track-video.sh [BUILD_DIR] [OUT_DIR] [TRUTH]   (extra flags: EXTRA="…")
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/duet-eval-track-video}
data=${DUET_DATA:-../shared/data}
truth=${3:-$data/pets2009-gt/gt-dev.txt}
duet="$build/duet"
mkdir -p "$out"
inputs=()
for t in 18_01 19_01 22_14 23_14; do inputs+=("$data/cmu/$t.bvh"); done
if [[ ! -f "$out/model.json" ]]; then
  "$duet" train hmm --input "${inputs[@]}" --unit cmu --frame body --states 12 --energy 0.97 \
    --fps 7 --out "$out/model.json" >/dev/null
fi
# shellcheck disable=SC2086
"$duet" eval track --video "$data/video/vtest.avi" \
  --camera "$data/calib/pets2009_view001/View_001.xml" --truth "$truth" \
  --model "$out/model.json" --csv "$out/frames.csv" --overlay "$out/overlay.mp4" ${EXTRA:-} \
  | tee "$out/table.txt"
