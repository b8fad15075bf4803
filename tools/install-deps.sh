#!/usr/bin/env bash
# Installs the Debian 12 packages kinhaptics needs, only those that are missing. Idempotent: a second run
# checks with dpkg and returns in well under a second. See third_party_notes.md for why each is here.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libbullet-dev libeigen3-dev
  libglfw3-dev libimgui-dev libgl-dev libgl1-mesa-dri
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libstb-dev
  libcairo2-dev libpango1.0-dev fonts-dejavu-core libdeflate-dev zlib1g-dev poppler-utils
  xvfb xauth
  clang libfuzzer-14-dev libclang-rt-14-dev clang-format-14
)

# --bench: also the optional packages of two benchmarks (MuJoCo for engine_mujoco_peer, hyperfine for
# bench/scenes/headless_runs.sh); the program and its tests need neither.
if [ "${1:-}" = "--bench" ]; then
  packages+=(libmujoco-dev hyperfine)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
