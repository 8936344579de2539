#pragma once
// The per-frame QA file of a recording, qa_frames.csv (as HOT3D ships its mask_qa_pass.csv):
// one row per frame, one column per track (objects, hands, views, and `recording` for what
// concerns all of it), each "pass" or "fail:" with the kinds of the findings covering it, so a
// dataset's users can drop the failing frames of the tracks they use without reading JSON.
#include <string>

#include "qa/finding.h"

namespace hocap::qa {

std::string qaFramesCsv(const RecordingFindings& recording);

}  // namespace hocap::qa
