#include "shortcuts.h"

namespace hocap::studio {

const std::vector<ShortcutInfo>& shortcutList() {
  static const std::vector<ShortcutInfo> list = {
      {QStringLiteral("Space"), QStringLiteral("Play / pause (30 frames/s)")},
      {QStringLiteral("Right / Left"), QStringLiteral("Next / previous frame")},
      {QStringLiteral("Shift+Right / Shift+Left"), QStringLiteral("10 frames on / back")},
      {QStringLiteral("Home / End"), QStringLiteral("First / last frame")},
      {QStringLiteral("N"), QStringLiteral("Next worst frame (by the quality tracks)")},
      {QStringLiteral("F"), QStringLiteral("Next QA finding (the quality scan's, in the QA findings dock)")},
      {QStringLiteral("1 - 9"), QStringLiteral("Enlarge feed 1-9 (again: back to the grid)")},
      {QStringLiteral("Esc"), QStringLiteral("Back to the grid; else clear the timeline's range")},
      {QStringLiteral("Click a feed"), QStringLiteral("Enlarge it; wheel zooms, drag pans")},
      {QStringLiteral("M"), QStringLiteral("Masks on / off")},
      {QStringLiteral("K"), QStringLiteral("Hand keypoints on / off")},
      {QStringLiteral("O"), QStringLiteral("Object mesh outlines on / off")},
      {QStringLiteral("D"), QStringLiteral("Depth colour map on / off")},
      {QStringLiteral("R"), QStringLiteral("Reset the 3D view")},
      {QStringLiteral("3D view: drag / wheel"), QStringLiteral("Rotate (trackball) / zoom; shift+drag pans")},
      {QStringLiteral("Ctrl+O"), QStringLiteral("Open a sequence")},
      {QStringLiteral("Ctrl+I"), QStringLiteral("Import a ROS bag of the rig as a recording")},
      {QStringLiteral("Ctrl+Shift+D"), QStringLiteral("Scan a dataset folder for faults without ground truth, recordings ranked")},
      {QStringLiteral("V / P / B / E / J"), QStringLiteral("Mode: view / prompt / brush / erase / drag hand joints")},
      {QStringLiteral("Prompt: left / right click"), QStringLiteral("Positive / negative point; drag moves it, double-click removes it")},
      {QStringLiteral("[ / ]"), QStringLiteral("Previous / next object")},
      {QStringLiteral("H"), QStringLiteral("Other hand (for joint drags)")},
      {QStringLiteral("Drag on the timeline"), QStringLiteral("Select frames (Esc clears)")},
      {QStringLiteral("A / Shift+A"), QStringLiteral("Object absent / present again in the selection")},
      {QStringLiteral("S"), QStringLiteral("Swap left and right hands in the selection")},
      {QStringLiteral("Alt+arrows, Alt+PgUp/PgDn"), QStringLiteral("Move the object 1 mm on this frame (held)")},
      {QStringLiteral("Alt+[ / Alt+]"), QStringLiteral("Turn the object 1 degree about z (held)")},
      {QStringLiteral("Ctrl+R"), QStringLiteral("Re-optimise around this frame with the fixes held")},
      {QStringLiteral("Ctrl+Z / Ctrl+Shift+Z"), QStringLiteral("Undo / redo (prompts, masks, fixes, runs)")},
      {QStringLiteral("F4"), QStringLiteral("Pipeline panel")},
      {QStringLiteral("Ctrl+Shift+O"), QStringLiteral("Object registry")},
      {QStringLiteral("Ctrl+L"), QStringLiteral("Label the images of a validation set")},
      {QStringLiteral("Ctrl+K"), QStringLiteral("Pick the chosen object's keypoints in the 3D view (again: save)")},
      {QStringLiteral("Ctrl+Backspace"), QStringLiteral("Remove the last picked keypoint")},
      {QStringLiteral("Ctrl+Shift+Q"), QStringLiteral("Quality report against ground truth or labels")},
      {QStringLiteral("Labelling: click / drag"), QStringLiteral("Place the current target / move a placed one")},
      {QStringLiteral("Labelling: Space, Enter"), QStringLiteral("Not visible; finish the image and go to the next unfinished")},
      {QStringLiteral("Labelling: PgUp / PgDn, C, A"), QStringLiteral("Previous / next image; compare with the annotation; offer every target")},
      {QStringLiteral("F1"), QStringLiteral("This list")},
  };
  return list;
}

}  // namespace hocap::studio
