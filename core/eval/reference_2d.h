#pragma once
// What the 2D error of an annotation is measured against, image by image: the object keypoints
// and hand joints as a person labelled them (validation labels), or as the synthetic truth puts
// them where they are visible. One shape for both, so one table serves both.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/annotation_sets.h"
#include "io/sequence.h"

namespace hocap::eval {

using Points2D = std::vector<std::optional<Eigen::Vector2d>>;  // one per keypoint, nothing if unlabelled

struct ImageReference {
  int view = 0;   // index in seq.realsense
  int frame = 0;
  std::vector<Points2D> objects;  // [object k]: its keypoints; empty if not labelled here
  std::array<Points2D, 2> hands;  // [side]: 21 joints; empty if not labelled here
};

struct Reference2D {
  std::string source;
  std::vector<std::vector<Eigen::Vector3d>> object_keypoints;  // [object k], object frame m
  std::vector<ImageReference> images;
};

// Objects and hands count in an image where the ground-truth mask shows at least `minVisiblePx`
// of them (the labels' own rule: a person labels what is seen), keypoints only inside the image.
// Without ground_truth/masks every projection inside the image counts.
Reference2D referenceFromGroundTruth(const io::Sequence& seq, const AnnotationSet& truth,
                                     std::vector<std::vector<Eigen::Vector3d>> objectKeypoints, int minVisiblePx = 500);

// The validation-label JSON (README.md, `hocap eval`):
// {"object_keypoints": {"<id>": [[x,y,z], ...]} (optional), "images": [{"serial", "frame",
//  "objects": {"<id>": [[u,v] or null, ...]}, "right": [[u,v] or null x21], "left": ...}]}.
// The file parsed, with its "images" list checked to be there; throws io::FormatError naming it.
nlohmann::json readLabelsFile(const std::filesystem::path& file);
// Throws io::FormatError naming the file and the entry that is wrong.
Reference2D readValidationLabels(const std::filesystem::path& file, const io::Sequence& seq,
                                 std::vector<std::vector<Eigen::Vector3d>> defaultKeypoints);

}  // namespace hocap::eval
