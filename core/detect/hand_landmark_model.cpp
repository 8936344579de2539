#include "detect/hand_landmark_model.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "io/format_error.h"

namespace hocap::detect {

HandLandmarkModel::HandLandmarkModel(const TfliteModel& model) : net_(buildTfliteNet(model)) {
  if (net_.inputShape.size() != 4 || net_.outputShapes.size() != 4)
    throw io::FormatError(net_.file, "hand landmark model: unexpected inputs or outputs");
  size_ = net_.inputShape[1];
  if (size_ < 16 || size_ > 4096) throw io::FormatError(net_.file, "hand landmark model: input of " + std::to_string(size_) + " pixels");
}

HandLandmarkResult HandLandmarkModel::run(const cv::Mat& rgb, const HandCrop& crop) {
  // crop pixel (u, v) -> image: centre + R(rotation) * ((u, v) / size - 1/2) * side
  const float k = crop.side / static_cast<float>(size_);
  const float c = std::cos(crop.rotation) * k, s = std::sin(crop.rotation) * k;
  const float half = static_cast<float>(size_) / 2;
  const cv::Matx23f cropToImage(c, -s, crop.centre.x - c * half + s * half, s, c, crop.centre.y - s * half - c * half);
  cv::Mat input;
  cv::warpAffine(rgb, input, cropToImage, cv::Size(size_, size_), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  net_.net.setInput(cv::dnn::blobFromImage(input, 1.0 / 255.0), "input");  // values in [0, 1]
  std::vector<cv::Mat> outs;
  net_.net.forward(outs, std::vector<cv::String>(net_.outputNames.begin(), net_.outputNames.end()));
  // Outputs in the model's order: landmarks (63, crop pixels), presence, handedness, world (63).
  // What the net computed is what is read: a model whose outputs are smaller is refused.
  if (outs.size() != 4 || outs[0].total() < 63 || outs[1].total() < 1 || outs[2].total() < 1 || outs[3].total() < 63)
    throw io::FormatError(net_.file, "hand landmark model: its outputs are smaller than 21 landmarks, presence, handedness, 21 world points");
  const float* lm = outs[0].ptr<float>();
  const float* world = outs[3].ptr<float>();
  HandLandmarkResult r;
  r.presence = outs[1].ptr<float>()[0];
  r.mediapipeLeftScore = outs[2].ptr<float>()[0];
  for (std::size_t j = 0; j < 21; ++j) {
    const cv::Vec2f p = cropToImage * cv::Vec3f(lm[3 * j], lm[3 * j + 1], 1.f);
    r.landmarks[j] = cv::Point3f(p[0], p[1], lm[3 * j + 2] * k);
    r.world[j] = cv::Point3f(world[3 * j], world[3 * j + 1], world[3 * j + 2]);
  }
  return r;
}

}  // namespace hocap::detect
