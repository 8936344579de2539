#pragma once
// What an annotator labels in one validation image, and where the current annotation expects
// each target to be: the object keypoints and the 21 joints of each hand, in one fixed order
// (objects, right hand, left hand). The labelling view offers only the targets the annotation
// shows in the image, so that an image costs one click per visible target plus one for
// "next"; the predicted points themselves stay hidden while labelling (no bias).
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/label_store.h"
#include "io/mesh_io.h"
#include "io/sequence.h"

namespace hocap::eval {

struct LabelTarget {
  std::string id;    // the label store's target: objectTarget / handTarget
  std::string name;  // for people: "011_banana keypoint 3", "right index_tip"
  int object = -1, keypoint = -1;  // an object keypoint
  int side = -1, joint = -1;       // a hand joint (side 0 right)
};

// Object keypoints first, then the right hand's joints, then the left's: the order a click
// moves through, the same for every image of a recording.
std::vector<LabelTarget> labellingTargets(const io::Sequence& seq, const std::vector<std::vector<Eigen::Vector3d>>& objectKeypoints);

// A small picture of where keypoint `k` is on the mesh: the mesh shaded, seen from the
// keypoint's side, the keypoint ringed. CV_8UC3 BGR, size x size.
cv::Mat keypointThumbnail(const io::TriangleMesh& mesh, const Eigen::Vector3d& keypoint, int size);

// One image ready to label.
struct PreparedImage {
  LabelImage image;
  cv::Mat bgr;        // the colour image; empty when `error` says why
  std::string error;
  std::vector<LabelTarget> targets;                        // all of the recording's targets
  std::vector<std::optional<Eigen::Vector2d>> predicted;   // per target: the annotation's point where it counts as seen
  std::string annotation;                                  // which annotation predicted ("Jointly refined", ...; empty: none)
  // Per target: keypointThumbnail at kThumbnailSize for object keypoints, empty for joints.
  // Rendered with the image, off the UI thread.
  std::vector<cv::Mat> thumbnails;
};

inline constexpr int kThumbnailSize = 132;

// Loads recordings on first use and keeps them (meshes, MANO, the latest annotation), so that
// going from image to image costs one JPEG decode and one render. prepare() may be called from
// a worker thread; calls are serialised.
class LabellingSource {
 public:
  // `registry`: where the picked keypoint vertices are (empty: the user's default);
  // `minVisiblePx`: the rule of referenceFromGroundTruth, applied to the annotation's render.
  explicit LabellingSource(std::filesystem::path registry = {}, std::filesystem::path manoDir = {}, int minVisiblePx = 500);
  ~LabellingSource();

  PreparedImage prepare(const LabelImage& image);

 private:
  struct Recording;
  Recording& recording(const std::string& folder);  // throws io::FormatError naming the folder

  std::filesystem::path registry_, manoDir_;
  int minVisiblePx_;
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Recording>> recordings_;
  std::map<std::string, std::string> failed_;  // recordings that could not be loaded, and why
};

}  // namespace hocap::eval
