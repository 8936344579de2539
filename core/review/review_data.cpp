#include "review/review_data.h"

#include <exception>

#include "io/annotation_files.h"
#include "pipeline/segmentation_source.h"
#include "io/layout_paths.h"

namespace fs = std::filesystem;

namespace hocap::review {

namespace {

// The HoloLens poses in the order a user trusts them: the released annotation, the refined
// result of the hololens stage, the raw head poses the refinement starts from.
std::vector<Eigen::Isometry3d> readPvPoses(const io::Sequence& seq, io::Problems& problems) {
  for (const auto& rel : {io::paths::kPosesPv, io::paths::kRefinedPvPoses, io::paths::kPvRawPoses}) {
    const auto path = seq.folder / rel;
    if (!fs::exists(path)) continue;
    try {
      return io::readPosesPv(path, seq.numFrames());
    } catch (const std::exception& e) {
      problems.push_back({path.string(), e.what(), -1});
    }
  }
  return {};
}

}  // namespace

std::shared_ptr<const ReviewData> ReviewData::open(const fs::path& folder, const fs::path& manoDir, io::Problems& problems) {
  auto load = io::loadSequence(folder);
  problems.insert(problems.end(), load.problems.begin(), load.problems.end());
  if (!load.sequence) return nullptr;
  auto d = std::make_shared<ReviewData>();
  d->seq_ = std::move(*load.sequence);
  const auto& seq = d->seq_;
  d->views_ = seq.realsense;
  if (seq.hololens) d->views_.push_back(*seq.hololens);
  // loadSequence reports missing RealSense folders; the HoloLens folder is checked here.
  if (seq.hololens && !fs::is_directory(seq.cameraDir(seq.hololens->serial)))
    problems.push_back({seq.cameraDir(seq.hololens->serial).string(), "image folder of the HoloLens is missing", -1});

  d->pv_ = readPvPoses(seq, problems);
  try {
    d->poses_ = pipeline::readReviewedPoses(seq);
  } catch (const std::exception& e) {
    problems.push_back({(seq.processedDir()).string(), std::string("poses not shown: ") + e.what(), -1});
    d->poses_ = {};
  }
  if (d->poses_.num_frames == 0) {
    d->poses_.num_frames = seq.numFrames();
    d->poses_.objects.assign(seq.objects.size(), std::vector<std::optional<Eigen::Isometry3d>>(static_cast<std::size_t>(seq.numFrames())));
    for (auto& h : d->poses_.hands) h.assign(static_cast<std::size_t>(seq.numFrames()), std::nullopt);
  }
  std::vector<std::string> skipped;
  d->meshes_.emplace(seq, manoDir, &skipped);
  for (const auto& why : skipped) problems.push_back({seq.modelsDir().string(), why, -1});
  const auto marks = seq.folder / pipeline::kHandmarksFile;
  if (fs::exists(marks)) {
    try {
      d->landmarks_ = pipeline::readHandLandmarks(marks, seq);
      for (const auto& why : d->landmarks_->problems) problems.push_back({marks.string(), why, -1});
    } catch (const std::exception& e) {
      problems.push_back({marks.string(), e.what(), -1});
    }
  }
  pipeline::StageContext ctx;  // the masks the stages would read here
  ctx.sequence = &seq;
  ctx.root = seq.folder;
  d->maskDir_ = pipeline::segmentationDir(ctx);
  d->problems_ = problems;
  return d;
}

std::optional<Eigen::Isometry3d> ReviewData::worldFromCam(int view, int frame) const {
  if (!isHoloLens(view)) return camera(view).world_from_cam;
  if (frame >= 0 && frame < static_cast<int>(pv_.size())) return pv_[static_cast<std::size_t>(frame)];
  return std::nullopt;
}

}  // namespace hocap::review
