#!/usr/bin/env bash
# Makes sure DUET_DATA holds the data the demo needs; fetches the public originals otherwise.
set -euo pipefail
data=${DUET_DATA:-../shared/data}
if [[ -f "$data/cmu/18_01.bvh" && -f "$data/video/vtest.avi" ]]; then
  exit 0
fi
echo "duet: no data in $data; fetching the public CMU trials with 'duet data fetch'"
build/duet data fetch --out "$data" 18_01 19_01 22_14 23_14
