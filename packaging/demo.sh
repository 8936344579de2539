#!/usr/bin/env bash
# The main job on the built-in demo sequence: a synthetic recording made by `hocap synth`
# (cached after the first run). Until the GUI and the pipeline stages exist, the demo prints
# `hocap info` of it; later it opens hocap-studio where there is a display and runs the
# pipeline headless where there is none.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
hocap="$repo/build/app/hocap/hocap"
cache=${HOCAP_DEMO_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/hocap-studio/demo}
seq=$(ls -d "$cache"/subject_1/*/ 2>/dev/null | head -n 1 || true)
if [ -z "$seq" ] || [ ! -f "$seq/ground_truth/synth.json" ]; then
  echo "demo: making the demo sequence in $cache (60 frames, 2 objects, both hands)"
  rm -rf "$cache"
  "$hocap" synth --out "$cache" --frames 60 --objects 2 --hands both --seed 1
  seq=$(ls -d "$cache"/subject_1/*/ | head -n 1)
fi
exec "$hocap" info "$seq"
