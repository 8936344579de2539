#!/usr/bin/env bash
# The main job on the built-in demo sequence: a synthetic recording made by `hocap synth`
# (cached after the first run). Where there is a display, it opens the review window on it
# (`hocap-studio --demo`, which makes the demo and runs the pipeline on first use); without
# one (or with HOCAP_DEMO_HEADLESS=1) it runs the whole pipeline (`--stages all`) headless and
# prints its results against the ground truth.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
hocap="$repo/build/app/hocap/hocap"
studio="$repo/build/app/hocap-studio/hocap-studio"
cache=${HOCAP_DEMO_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/hocap-studio/demo}
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && [ -z "${HOCAP_DEMO_HEADLESS:-}" ] && [ -x "$studio" ]; then
  echo "demo: opening hocap-studio on the demo sequence in $cache"
  export HOCAP_DEMO_DIR="$cache"
  # Qt's xcb platform: VTK's OpenGL needs GLX (stack-notes.md).
  exec env QT_QPA_PLATFORM=xcb "$studio" --demo
fi
seq=$(ls -d "$cache"/subject_1/*/ 2>/dev/null | head -n 1 || true)
if [ -z "$seq" ] || [ ! -f "$seq/ground_truth/synth.json" ]; then
  echo "demo: making the demo sequence in $cache (60 frames, 2 objects, both hands)"
  # Only the demo's own folder (marked) or an empty one is ever deleted.
  if [ -d "$cache" ] && [ -n "$(ls -A "$cache")" ] && [ ! -f "$cache/.hocap-demo" ]; then
    echo "demo: $cache holds other files: not deleting them (set HOCAP_DEMO_DIR to an empty folder)" >&2
    exit 2
  fi
  rm -rf "$cache"
  mkdir -p "$cache"
  echo "made by packaging/demo.sh; deleted and made again when incomplete" > "$cache/.hocap-demo"
  "$hocap" synth --out "$cache" --frames 60 --objects 2 --hands both --seed 1
  seq=$(ls -d "$cache"/subject_1/*/ | head -n 1)
fi
"$hocap" info --quick "$seq" | head -n 20
echo
"$hocap" run "$seq" --stages all
echo
echo "demo: object poses against the ground truth"
/usr/bin/python3 "$repo/tests/acceptance/evaluate_object_poses.py" "$seq" || echo "demo: (below the issue's bar on this short sequence)"
echo
echo "demo: hand joints against the ground truth"
/usr/bin/python3 "$repo/tests/acceptance/evaluate_hand_joints.py" "$seq" || echo "demo: (below the issue's bar on this short sequence)"
/usr/bin/python3 "$repo/tests/acceptance/evaluate_hand_fit.py" "$seq" || echo "demo: (below the issue's bar on this short sequence)"
echo
echo "demo: joint refinement, HoloLens poses and label files against the ground truth"
for check in evaluate_joint evaluate_hololens evaluate_labels; do
  /usr/bin/python3 "$repo/tests/acceptance/$check.py" "$seq" || echo "demo: (below the issue's bar on this short sequence)"
done
echo
echo "demo: hocap eval (the paper's table per stage, self-consistency, calibration check, a report)"
"$hocap" eval "$seq" --report "$cache/report"
echo "demo: report in $cache/report/index.html"
