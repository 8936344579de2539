#!/usr/bin/env bash
# HO-Cap Studio set-up on Debian 12: installs what is missing, configures and builds, then
#   --demo   runs the main job on the built-in demo sequence (see packaging/demo.sh)
#   --test   runs the whole test suite under Xvfb (what CI runs)
#   (none)   stops after the build
# Idempotent: installed packages are skipped, an existing build tree is reused.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=${1:-build}
case "$mode" in
  --demo|--test|build|--build) ;;
  -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
  *) echo "setup.sh: unknown option '$mode' (use --demo, --test or nothing)" >&2; exit 2 ;;
esac

# The packages of the design card, the build tools, and what the tests use. ROS 1's bag
# library reads capture bags (hocap import-bag); its headers include ROS 2's pluginlib stack.
# clang with its runtime (libFuzzer, ASan/UBSan) builds the fuzz harnesses (tests/fuzz); lld
# links (four times faster than GNU ld on the test programs).
packages=(
  build-essential cmake ninja-build pkg-config ccache file lld
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev libqt6sql6-sqlite
  libvtk9-dev libceres-dev libopencv-dev libpcl-dev libassimp-dev libglm-dev libeigen3-dev
  libgl1-mesa-dev libgl1-mesa-dri
  libyaml-cpp-dev libzip-dev libsqlite3-dev nlohmann-json3-dev libcli11-dev zlib1g-dev
  xvfb xauth x11-utils
  python3 python3-numpy python3-scipy python3-yaml python3-pil
  opencv-doc libcgal-demo
  slurm-wlm munge
  librosbag-storage-dev libsensor-msgs-dev libgeometry-msgs-dev
  pluginlib-dev libclass-loader-dev librcpputils-dev librcutils-dev libament-index-cpp-dev
  libdeflate-dev
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages already installed"
fi

# MediaPipe Hands' model files (Apache-2.0) for core/detect's HandLandmarker, from npm, never
# committed: into the folder HandLandmarker looks in after $HOCAP_MEDIAPIPE_DIR.
mediapipe_prefix=${XDG_CACHE_HOME:-$HOME/.cache}/hocap-studio/mediapipe
mediapipe_version=0.4.1675469240
if [ ! -f "$mediapipe_prefix/node_modules/@mediapipe/hands/hand_landmark_full.tflite" ] ||
   ! grep -q "\"version\": \"$mediapipe_version\"" "$mediapipe_prefix/node_modules/@mediapipe/hands/package.json"; then
  if ! command -v npm >/dev/null; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo=sudo
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
  fi
  echo "setup: installing npm @mediapipe/hands@$mediapipe_version into $mediapipe_prefix"
  mkdir -p "$mediapipe_prefix"
  npm install --prefix "$mediapipe_prefix" --no-audit --no-fund "@mediapipe/hands@$mediapipe_version"
else
  echo "setup: MediaPipe hand models present in $mediapipe_prefix"
fi

cd "$repo"
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}
# Paths relative to the checkout in ccache's keys, so that a clone in another folder (CI's)
# reuses what an earlier build compiled.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$repo} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
if [ ! -f build/CMakeCache.txt ]; then
  cmake --preset default
fi
jobs=$(nproc)
cmake --build build -j"$jobs"

case "$mode" in
  --demo) exec bash "$repo/packaging/demo.sh" ;;
  --test) exec bash "$repo/packaging/run-tests.sh" ;;
esac
