#!/usr/bin/env bash
# The main job on the built-in demo sequence.
# Until the synthetic world (`hocap synth`) and the GUI exist, the demo sequence is the small
# HO-Cap-layout tree of the test fixtures, and the demo prints `hocap info` of it.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cache=${HOCAP_DEMO_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/hocap-studio/demo-fixture}
if [ ! -f "$cache/expected.json" ]; then
  echo "demo: writing the demo sequence to $cache"
  /usr/bin/python3 "$repo/tests/fixtures/make_hocap_tree.py" "$cache" --frames 5
fi
seq=$(ls -d "$cache"/subject_*/*/ | head -n 1)
exec "$repo/build/app/hocap/hocap" info "$seq"
