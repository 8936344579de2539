#pragma once
// The keyboard shortcuts, in the conventions of video annotation tools (space plays, arrows
// step, shift steps by ten), listed once so Help > Shortcuts and the menus say the same.
#include <QString>
#include <vector>

namespace hocap::studio {

struct ShortcutInfo {
  QString keys;
  QString action;
};

const std::vector<ShortcutInfo>& shortcutList();

}  // namespace hocap::studio
