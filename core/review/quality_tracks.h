#pragma once
// Every per-frame quality track of a sequence for the timeline: the quality.json files the
// stages wrote under processed/ (architecture.md's shape), one track per stage, subject
// (object id, right, left) and metric. A track's values are turned into a "badness" in [0,1]
// so tracks of different units share one colour scale and one "next worst frame".
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/problem.h"

namespace hocap::review {

struct QualityTrack {
  std::string stage;    // "object-track"
  std::string subject;  // "G01_1", "right", "left"
  std::string metric;   // "sdf_mm"
  std::string unit;     // "mm", "px", "deg", "ratio", or empty
  std::vector<std::optional<float>> values;  // one per frame; empty = no value
  // Where the value is bad (1) or good (0); no value gives nothing.
  std::optional<float> badness(int frame) const;
  bool higherIsBetter = false;  // ratios such as IoU or coverage
  float good = 0, bad = 1;      // values mapped to badness 0 and 1 (from the track's spread)
};

struct QualityTracks {
  int num_frames = 0;
  std::vector<QualityTrack> tracks;
  io::Problems problems;  // unreadable or malformed files (the timeline says so; others still load)
};

// Which way a metric improves, from its name and unit: errors, residuals, changes, swaps are
// better low; ratios (IoU, confidence, inlier fraction) and counts of evidence (views, points,
// joints, mask pixels) better high.
bool isHigherBetter(const std::string& metric, const std::string& unit);
// Sets higherIsBetter, good and bad from the track's own values: good at the median, bad six
// robust standard deviations (1.4826 x the median absolute deviation) to the worse side. Robust
// to outliers and to bad stretches of any length; unlike a percentile it does not paint the
// worst 5% of a healthy track red. The deviation has a floor (0.01 for ratios, 0.25 or 2% of the
// median for counts, 1% of the median otherwise) so a flat track does not turn every wiggle red.
void fitBadnessAnchors(QualityTrack& track);

// Reads every processed/**/quality.json of `sequenceFolder` except those under processed/backup.
QualityTracks readQualityTracks(const std::filesystem::path& sequenceFolder, int numFrames);
QualityTracks parseQualityJson(const std::string& text, const std::filesystem::path& file, int numFrames);

// "Next worst frame": frames ranked by their worst badness over all tracks (descending; among
// equally bad frames, those further beyond the bad anchor first; then by frame index); returns
// the first frame after `from`'s place in that ranking that is bad at all (badness > 0) and lies
// more than `minGap` frames from `from`, so repeated presses walk from the worst stretch to the
// next worse ones. Past the last bad one, or when `from` has no value, it starts again at the
// worst (still more than `minGap` from `from` if it can). `from` = -1 gives the worst frame.
// -1 when no track has a value.
int nextWorstFrame(const QualityTracks& q, int from, int minGap = 5);

}  // namespace hocap::review
