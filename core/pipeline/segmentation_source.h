#pragma once
// Where the stages read object masks from (the contracts): processed/segmentation/sam2/ when
// it exists (imported, or a SAM2 worker's), else processed/segmentation/studio/ (the built-in
// segmenter's); both hold <serial>/mask/mask_XXXXXX.png with value = object index + 1.
#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "detect/multi_view_segmenter.h"
#include "geometry/pinhole_camera.h"
#include "pipeline/prompt_set.h"
#include "pipeline/stage.h"

namespace hocap::pipeline {

// As ctx.mask_source names it (the contracts' setting), by default sam2/ if it exists.
std::filesystem::path segmentationDir(const StageContext& ctx);

// The clicks of processed/studio/prompts.json (positive ones), per object.
struct ObjectPrompt {
  int object = 0;
  int view = 0;  // the clicked view
  int frame = 0;
  std::vector<Eigen::Vector2d> clicks;
};
// The positive clicks of every entry of `prompts`, for the objects of the sequence; entries of
// serials that are not its RealSense cameras are left out (and named in `unknownViews`).
std::vector<ObjectPrompt> objectPrompts(const io::Sequence& seq, const PromptSet& prompts, std::vector<std::string>* unknownViews = nullptr);
// objectPrompts of the file; throws io::FormatError naming it (missing, malformed, an unknown
// serial, no positive click at all).
std::vector<ObjectPrompt> readPrompts(const std::filesystem::path& file, const io::Sequence& seq);
// prompts.json's "absent" ranges per object (the annotator said it is not in the scene there):
// absent[k] for object k of the sequence; a missing key is none. Throws io::FormatError.
std::vector<std::vector<FrameRange>> readAbsentRanges(const std::filesystem::path& file, const io::Sequence& seq);
// Each object's prompt points in view v at frame f: its own clicks there, and the clicks of
// other views carried with their depth (detect::carryClicks); `depth` is view v's at f. A clicked
// view whose depth cannot be read is skipped, with a line in `problems`.
std::vector<std::vector<Eigen::Vector2d>> promptSeeds(const io::Sequence& seq, const std::vector<ObjectPrompt>& prompts, int v, int f,
                                                      const cv::Mat& depth, std::vector<std::string>* problems = nullptr);
// The images and prompt seeds of frame f for the RealSense views `used`, decoded on up to
// `threads` threads; an unreadable view is left empty with a line in `failures`.
detect::MultiViewSegmenter::Frame readSegmenterFrame(const io::Sequence& seq, const std::vector<ObjectPrompt>& prompts, const std::vector<int>& used,
                                                     int f, int threads, std::vector<FrameFailure>& failures);
geometry::PinholeCamera pinhole(const io::Camera& c);
// Each object's reach from its mesh's box centre (the segmenter bounds its masks by it); throws
// io::FormatError naming an unreadable mesh.
std::vector<double> objectRadii(const io::Sequence& seq);

// The segment stage's quality: per object and frame, how many views show it and with how many
// pixels. count() may run on several threads for distinct views.
class MaskCoverage {
 public:
  explicit MaskCoverage(const io::Sequence& seq);
  void count(int view, int frame, const cv::Mat& labels);
  QualityTable table(FrameRange frames) const;

 private:
  const io::Sequence& seq_;
  int K_;
  std::vector<int> pixels_;  // (view, object, frame)
};

// The prompt segmentation of `segment` without SAM2 masks (or with --redetect), written to
// processed/segmentation/studio/ by the built-in detect::PromptSegmenter, or, with a segmenter
// worker configured, to processed/segmentation/sam2/ by that worker.
StageReport runBuiltinSegmentation(const StageContext& ctx);
StageReport runWorkerSegmentation(const StageContext& ctx, const std::vector<ObjectPrompt>& prompts);

}  // namespace hocap::pipeline
