#include "qa/view_evidence.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "concurrency/parallel_for.h"
#include "geometry/rasterizer.h"
#include "io/annotation_files.h"
#include "io/image_io.h"

namespace hocap::qa {
namespace fs = std::filesystem;

namespace {

constexpr std::uint8_t kRightLabel = 5, kLeftLabel = 6;

// Label value -> track name: objects 1..K in object_ids order, 5 right, 6 left.
std::vector<std::string> trackNames(const io::Sequence& seq) {
  std::vector<std::string> names(7);
  for (std::size_t k = 0; k < seq.objects.size() && k < 4; ++k) names[k + 1] = seq.objects[k].id;
  names[kRightLabel] = "right";
  names[kLeftLabel] = "left";
  return names;
}

std::optional<double> jointError(const io::LabelFrame& l, int side) {
  double sum = 0;
  int n = 0;
  const Eigen::Matrix3d K = l.cam_K.cast<double>();
  for (int j = 0; j < io::kNumHandJoints; ++j) {
    const auto& p3 = l.hand_joints_3d[static_cast<std::size_t>(side)][static_cast<std::size_t>(j)];
    const auto& p2 = l.hand_joints_2d[static_cast<std::size_t>(side)][static_cast<std::size_t>(j)];
    if (p2.x() < 0 || p2.y() < 0 || p3.z() <= 0 || (p3.array() == -1.f).all()) continue;
    const Eigen::Vector3d uv = K * p3.cast<double>();
    sum += (uv.head<2>() / uv.z() - p2.cast<double>()).norm();
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

}  // namespace

ViewEvidence gatherViewEvidence(const io::Sequence& seq, const pipeline::AnnotationPoses& poses, const pipeline::SceneMeshes* scene,
                                const ViewEvidenceOptions& o) {
  const int n = seq.numFrames();
  const auto names = trackNames(seq);
  const std::size_t V = seq.realsense.size();
  ViewEvidence out;
  out.joints_px.assign(V, {Series(static_cast<std::size_t>(n)), Series(static_cast<std::size_t>(n))});
  out.mask_miss.resize(V);
  // Every track's series exists before the threads start: they only write into them (map::at
  // is a read of the map).
  for (std::size_t label = 1; label < names.size(); ++label) {
    if (names[label].empty()) continue;
    out.depth_mm[names[label]] = Series(static_cast<std::size_t>(n));
    for (auto& m : out.mask_miss) m[names[label]] = Series(static_cast<std::size_t>(n));
  }
  // Per frame, the problems met (merged in frame order afterwards, so the order is the threads').
  std::vector<std::vector<io::Problem>> problems(static_cast<std::size_t>(n));
  std::vector<std::vector<geometry::Rasterizer>> rasterSets(static_cast<std::size_t>(concurrency::slotsFor(n, o.threads)));
  concurrency::parallelFor(n, o.threads, [&](int f, int slot) {
    auto& rasters = rasterSets[static_cast<std::size_t>(slot)];
    if (rasters.empty() && scene)
      for (const auto& cam : seq.realsense) {
        const geometry::PinholeCamera full{cam.K, cam.world_from_cam.value_or(Eigen::Isometry3d::Identity()), cam.width, cam.height};
        rasters.emplace_back(geometry::scaledCamera(full, o.scale, full.world_from_cam));
      }
    const auto fi = static_cast<std::size_t>(f);
    std::array<std::vector<float>, 7> residuals;  // per label, all views
    for (std::size_t v = 0; v < V; ++v) {
      const auto& cam = seq.realsense[v];
      std::optional<io::LabelFrame> label;
      if (const auto path = seq.labelPath(cam.serial, f); fs::exists(path)) {
        try {
          label = io::readLabelFrame(path, cam.height, cam.width);
        } catch (const std::exception& e) {
          problems[fi].push_back({path.string(), e.what(), f});
        }
      }
      if (label)
        for (int s = 0; s < 2; ++s) out.joints_px[v][static_cast<std::size_t>(s)][fi] = jointError(*label, s);
      if (!scene || !cam.world_from_cam) continue;
      auto& r = rasters[v];
      r.clear();
      scene->draw(r, poses, f);
      cv::Mat depth;
      if (const auto path = seq.depthPath(cam.serial, f); fs::exists(path)) {
        try {
          depth = io::readDepthImage(path);
        } catch (const std::exception& e) {
          problems[fi].push_back({path.string(), e.what(), f});
        }
      }
      const cv::Mat& rl = r.labels();
      const cv::Mat& rz = r.depth();
      // Full-resolution pixel of a rendered one: u = (x + 0.5) / s - 0.5, to the nearest.
      const auto full = [&](int x, double size) { return std::clamp(static_cast<int>(std::lround((x + 0.5) / o.scale - 0.5)), 0, static_cast<int>(size) - 1); };
      std::array<int, 7> both{}, either{};
      const bool masks = label && label->seg_mask.rows == cam.height && label->seg_mask.cols == cam.width;
      const bool haveDepth = !depth.empty() && depth.rows == cam.height && depth.cols == cam.width;
      for (int y = 0; y < rl.rows; ++y) {
        const int Y = full(y, cam.height);
        const auto* lrow = rl.ptr<std::uint8_t>(y);
        const auto* zrow = rz.ptr<float>(y);
        const auto* drow = haveDepth ? depth.ptr<std::uint16_t>(Y) : nullptr;
        const auto* mrow = masks ? label->seg_mask.ptr<std::uint8_t>(Y) : nullptr;
        for (int x = 0; x < rl.cols; ++x) {
          const std::uint8_t t = lrow[x];
          const int X = mrow || drow ? full(x, cam.width) : 0;
          if (mrow) {
            const std::uint8_t m = mrow[X];
            if (t > 0 && t < 7) ++either[t];
            if (m > 0 && m < 7 && m != t) ++either[m];
            if (t > 0 && t < 7 && m == t) ++both[t];
          }
          if (!drow || t == 0 || t >= 7 || drow[X] == 0) continue;
          const double d = drow[X] * 1e-3 - zrow[x];
          if (d < -o.occluder_m) continue;
          residuals[t].push_back(static_cast<float>(std::min(std::abs(d), o.cap_m)));
        }
      }
      if (masks)
        for (std::size_t t = 1; t < 7; ++t)
          if (!names[t].empty() && either[t] >= o.min_pixels) out.mask_miss[v].at(names[t])[fi] = 1.0 - static_cast<double>(both[t]) / either[t];
    }
    for (std::size_t t = 1; t < 7; ++t) {
      auto& rv = residuals[t];
      if (names[t].empty() || static_cast<int>(rv.size()) < o.min_pixels) continue;
      const auto mid = rv.begin() + static_cast<std::ptrdiff_t>(rv.size() / 2);
      std::nth_element(rv.begin(), mid, rv.end());
      out.depth_mm.at(names[t])[fi] = *mid * 1000.0;
    }
  }, o.cancel);
  for (auto& p : problems)
    for (auto& q : p) out.unreadable.push_back(std::move(q));
  return out;
}

}  // namespace hocap::qa
