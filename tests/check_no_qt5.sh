#!/usr/bin/env bash
# Fails if any executable we built links a Qt5 library (directly or through a dependency).
set -euo pipefail
build=${1:?usage: check_no_qt5.sh BUILD_DIR}
checked=0
bad=0
while IFS= read -r -d '' bin; do
  # Only ELF files we built: executables under the build tree, not CMake's probes.
  case "$bin" in */CMakeFiles/*) continue ;; esac
  file -b "$bin" 2>/dev/null | grep -q '^ELF' || head -c4 "$bin" | grep -q 'ELF' || continue
  checked=$((checked + 1))
  if ldd "$bin" | grep -E 'libQt5' >/dev/null; then
    echo "Qt5 linked into $bin:"; ldd "$bin" | grep -E 'libQt5'
    bad=$((bad + 1))
  fi
  ldd "$bin" | grep -q 'libQt6Core' && echo "ok (Qt6): $bin" || echo "ok (no Qt): $bin"
done < <(find "$build" -type f -executable -print0)
echo "$checked binaries checked, $bad with Qt5"
[ "$checked" -gt 0 ] || { echo "no binaries found under $build"; exit 1; }
[ "$bad" -eq 0 ]
