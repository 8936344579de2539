#pragma once
// `hocap eval --against DIR`: two annotations of the same recording side by side, frame by
// frame (ours against a released HO-Cap annotation, or two runs with different settings):
// where they differ, by how much, and which frames to look at first.
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "eval/annotation_sets.h"
#include "eval/self_consistency.h"

namespace hocap::eval {

struct AnnotationComparison {
  // "<object id>" -> rot_deg / trans_mm / add_mm per frame; "right"/"left" -> mpjpe_mm per frame.
  std::map<std::string, std::map<std::string, FrameSeries>> tracks;
  std::vector<double> frame_difference;  // per frame: the largest ADD or MPJPE (mm) of the frame
  std::vector<int> worst_frames;
  nlohmann::json toJson(std::size_t worstCount = 20) const;
};

AnnotationComparison compareAnnotations(const io::Sequence& seq, const pipeline::SceneMeshes& scene, const AnnotationSet& a,
                                        const AnnotationSet& b);

}  // namespace hocap::eval
