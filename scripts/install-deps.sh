#!/usr/bin/env bash
# Installs the Debian packages duet needs to build, test and run its demo. Idempotent: does
# nothing when every package is already installed.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  libeigen3-dev libopencv-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libplplot-dev plplot-driver-cairo ffmpeg libssl-dev curl
  chromium
  python3-dev python3-numpy pybind11-dev python3-pybind11 python3-pytest python3-matplotlib
)
missing=()
# Node.js and npm bundle the web front end at build time; a machine that already has them (from
# NodeSource, say) keeps its own, since Debian's npm conflicts with those.
if ! command -v npm >/dev/null 2>&1; then packages+=(nodejs npm); fi
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "duet: installing Debian packages: ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
