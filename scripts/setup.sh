#!/usr/bin/env bash
# Installs, from Debian's packages only, whatever bihrt needs to build, test and benchmark.
# Idempotent: packages already present are left alone, so a machine that has them all needs
# no network at all.
set -euo pipefail

packages=(
  cmake make g++ pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev libembree-dev
  libcli11-dev nlohmann-json3-dev libstb-dev libtinygltf-dev
  assimp-testmodels
  clang-14 libclang-rt-14-dev
  libsdl2-dev libimgui-dev
  openmpi-bin libopenmpi-dev
  xvfb xauth ffmpeg
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
