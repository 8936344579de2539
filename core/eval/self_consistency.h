#pragma once
// How good an annotation is when nothing is known to be true: signs that can be read from the
// recording itself, per frame — the objects' SDF residuals (the depth does not sit on the
// posed mesh), the hand joints' disagreement with the 2D detections in every view, hands inside
// objects, and jitter (the part of the poses' motion no smooth motion explains: real hands and
// objects accelerate smoothly). Each
// sign is scaled by its own robust spread over the sequence, so a frame that is off on any one
// of them rises to the top of the list a reviewer works through.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/annotation_sets.h"
#include "eval/penetration.h"

namespace hocap::eval {

using FrameSeries = std::vector<std::optional<double>>;

struct SelfConsistency {
  // sign -> per frame (worst track of the frame), with its unit
  std::map<std::string, FrameSeries> signs;
  std::map<std::string, std::string> units;
  // sign -> track ("<object id>", "right", "left") -> per frame, for the plots
  std::map<std::string, std::map<std::string, FrameSeries>> tracks;
  std::vector<double> score;       // per frame: the largest scaled sign (0 = typical)
  std::vector<int> worst_frames;   // by score, worst first
  std::vector<int> flagged;        // frames with score above kFlagScore, in order

  nlohmann::json toJson(std::size_t worstCount = 20) const;
};

inline constexpr double kFlagScore = 6.0;

// `set`: the annotation judged; `root`: where the stage results are (their quality.json and the
// hand detections are read from there when present).
SelfConsistency selfConsistency(const io::Sequence& seq, const std::filesystem::path& root, const AnnotationSet& set,
                                const PenetrationSeries& penetration);

// Robust scale of a series: 1.4826 * median absolute deviation, at least `floor`.
double robustScale(const std::vector<double>& values, double floor);

}  // namespace hocap::eval
