#pragma once
// What every kind of finding shares: a per-frame sign is judged against its track's own robust
// spread (median and MAD over the recording), and flagged frames close together are one
// stretch, because a reviewer fixes a stretch, not a frame.
#include <optional>
#include <utility>
#include <vector>

#include "pipeline/frame_range.h"

namespace hocap::qa {

using Series = std::vector<std::optional<double>>;

double median(std::vector<double> values);  // 0 for none
// Median and 1.4826 MAD (a standard deviation for normal data) of the values present.
std::pair<double, double> robustSpread(const Series& values);

// Runs of flagged frames; flagged frames at most `mergeGap` apart join one run (1: only
// consecutive ones). Half-open.
std::vector<pipeline::FrameRange> flaggedStretches(const std::vector<bool>& flagged, int mergeGap);

// A sign's outliers: frames whose value lies `min_score` robust spreads (at least `floor`)
// above the track's median and at least `min_value` (what is past the sensor's noise), merged.
struct OutlierRule {
  double min_score = 12;
  double min_value = 0;
  double floor = 0;
  int merge_gap = 3;
};
struct OutlierRun {
  pipeline::FrameRange frames;
  double score = 0;  // the worst frame's robust z
  double worst = 0;  // and its largest value
};
std::vector<OutlierRun> outlierRuns(const Series& values, const OutlierRule& rule, double* medianOut = nullptr);

// The largest value present in `values` over `range` (0 if none).
double maxOver(const Series& values, pipeline::FrameRange range);

}  // namespace hocap::qa
