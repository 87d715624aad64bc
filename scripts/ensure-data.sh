#!/usr/bin/env bash
# Makes sure DUET_DATA holds what `duet demo` needs, fetching the public originals where it does
# not: the CMU trials from mocap.cs.cmu.edu (`duet data fetch`, SHA-256 checked where duet knows
# the file) and vtest.avi from Debian's opencv-doc package. The PETS 2009 calibration of that
# camera is not in Debian; without it the demo uses a stand-in camera and says so.
set -euo pipefail
data=${DUET_DATA:-../shared/data}
have_trial() { [[ -f "$data/cmu/$1.bvh" || -f "$data/cmu/$1.amc" ]]; }
missing=()
for t in 18_01 19_01 18_04 19_04 18_06 19_06 20_04 21_04 22_14 23_14; do have_trial "$t" || missing+=("$t"); done
if ((${#missing[@]} > 0)); then
  echo "duet: fetching the CMU trials ${missing[*]} into $data with 'duet data fetch'"
  build/duet data fetch --out "$data" "${missing[@]}"
fi
if [[ ! -f "$data/video/vtest.avi" ]]; then
  doc=/usr/share/doc/opencv-doc/examples/data/vtest.avi
  if [[ ! -f $doc && ! -f $doc.gz ]]; then
    echo "duet: installing Debian's opencv-doc for vtest.avi (the demo's street footage)"
    sudo=""
    if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends opencv-doc
  fi
  mkdir -p "$data/video"
  if [[ -f $doc ]]; then cp "$doc" "$data/video/vtest.avi"; else gzip -dc "$doc.gz" >"$data/video/vtest.avi"; fi
fi
