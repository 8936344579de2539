#!/usr/bin/env bash
# The whole test suite through ctest under a real X server (Xvfb, GLX), as CI runs it.
# Extra arguments go to ctest (e.g. -R test_npy). Acceptance runs: -L acceptance.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
label_args=(-LE acceptance)
for a in "$@"; do [ "$a" = "-L" ] && label_args=(); done
exec xvfb-run -a -s "-screen 0 1920x1080x24" \
  ctest --test-dir build --output-on-failure -j"$(nproc)" "${label_args[@]}" "$@"
