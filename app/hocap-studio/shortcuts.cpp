#include "shortcuts.h"

namespace hocap::studio {

const std::vector<ShortcutInfo>& shortcutList() {
  static const std::vector<ShortcutInfo> list = {
      {QStringLiteral("Space"), QStringLiteral("Play / pause (30 frames/s)")},
      {QStringLiteral("Right / Left"), QStringLiteral("Next / previous frame")},
      {QStringLiteral("Shift+Right / Shift+Left"), QStringLiteral("10 frames on / back")},
      {QStringLiteral("Home / End"), QStringLiteral("First / last frame")},
      {QStringLiteral("N"), QStringLiteral("Next worst frame (by the quality tracks)")},
      {QStringLiteral("1 - 9"), QStringLiteral("Enlarge feed 1-9 (again: back to the grid)")},
      {QStringLiteral("Esc"), QStringLiteral("Back to the grid")},
      {QStringLiteral("Click a feed"), QStringLiteral("Enlarge it; wheel zooms, drag pans")},
      {QStringLiteral("M"), QStringLiteral("Masks on / off")},
      {QStringLiteral("K"), QStringLiteral("Hand keypoints on / off")},
      {QStringLiteral("O"), QStringLiteral("Object mesh outlines on / off")},
      {QStringLiteral("D"), QStringLiteral("Depth colour map on / off")},
      {QStringLiteral("R"), QStringLiteral("Reset the 3D view")},
      {QStringLiteral("3D view: drag / wheel"), QStringLiteral("Rotate (trackball) / zoom; shift+drag pans")},
      {QStringLiteral("Ctrl+O"), QStringLiteral("Open a sequence")},
      {QStringLiteral("F1"), QStringLiteral("This list")},
  };
  return list;
}

}  // namespace hocap::studio
