#pragma once
// What a recording's own spread cannot show: a track that is off in every frame has no outlier
// frames. Each recording's typical value of a sign (its median over the frames, per track) is
// judged against the same sign's typical values over the whole dataset, per object and for
// the hands together; a recording far past them gets a finding over all its frames.
#include <vector>

#include "qa/finding.h"

namespace hocap::qa {

struct DatasetSpreadParams {
  double min_score = 12;     // robust spreads past the dataset's median
  double depth_mm = 5;       // and at least this far off the depth ...
  double joints_px = 3;      // ... or this far off the label's own projection
  int min_recordings = 4;    // fewer: no dataset spread to speak of
};

// Uses the recordings' `signs` (depth_mm, label_joints_px), which the scan and its cache keep.
void addDatasetSpreadFindings(std::vector<RecordingFindings>& recordings, const DatasetSpreadParams& params = {});

}  // namespace hocap::qa
