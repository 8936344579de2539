#include "detect/pose_estimator.h"

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/image_io.h"
#include "io/pose_text.h"
#include "io/sequence.h"

namespace hocap::detect {
namespace fs = std::filesystem;

PoseEstimate ObInCamImporter::estimate(const PoseQuery& q) {
  const fs::path file = dir_ / q.serial / (io::frameId(q.frame) + ".txt");
  if (!fs::exists(file)) return {};
  try {
    const auto t = io::readPoseText(file);
    return {t.pose, {}};  // all -1: the estimator had nothing here, as for a hidden object
  } catch (const io::FormatError& e) {
    return {std::nullopt, e.what()};
  }
}

namespace {
WorkerConfig asPoseEstimator(WorkerConfig c) {
  c.kind = WorkerKind::PoseEstimator;
  return c;
}
}  // namespace

WorkerPoseEstimator::WorkerPoseEstimator(WorkerConfig config, fs::path scratch)
    : worker_(asPoseEstimator(std::move(config))), scratch_(std::move(scratch)) {}

std::string WorkerPoseEstimator::name() const { return "worker " + worker_.executable(); }

PoseEstimate WorkerPoseEstimator::estimate(const PoseQuery& q) {
  fs::path mask = scratch_ / q.serial / (q.object_id + "_" + io::frameId(q.frame) + ".png");
  try {
    const cv::Mat labels = io::readMaskImage(q.label_mask);
    const cv::Mat binary = labels == q.label_value;
    if (cv::countNonZero(binary) == 0) return {};  // not seen in this view: nothing to ask
    // Encoded here and written atomically (not cv::imwrite to the path): a scratch folder
    // shared with the worker never has a half-written mask or one written through a link.
    std::vector<std::uint8_t> png;
    if (!cv::imencode(".png", binary, png)) return {std::nullopt, mask.string() + ": cannot encode the mask for the worker"};
    io::writeFileAtomic(mask, std::as_bytes(std::span<const std::uint8_t>(png)), io::FileSync::Later);
  } catch (const io::FormatError& e) {
    return {std::nullopt, e.what()};
  }
  auto request = poseRequest(q.image, q.depth, mask, q.K, q.mesh);
  request["object_id"] = q.object_id;
  request["serial"] = q.serial;
  request["frame"] = q.frame;
  const auto r = worker_.request(std::move(request));
  std::error_code ec;
  fs::remove(mask, ec);
  if (!r.ok) return {std::nullopt, r.error};
  Eigen::Isometry3d T;
  T.matrix() = answerPose(r.answer);
  return {T, {}};
}

}  // namespace hocap::detect
