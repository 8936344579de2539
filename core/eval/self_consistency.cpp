#include "eval/self_consistency.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numeric>

#include "geometry/pinhole_camera.h"
#include "geometry/se3.h"
#include "io/format_error.h"
#include "io/yaml_fields.h"
#include "pipeline/hand_landmarks.h"
#include "eval/errors_2d.h"
#include "pipeline/quality.h"
#include "io/layout_paths.h"

namespace hocap::eval {
namespace fs = std::filesystem;
namespace {

std::optional<pipeline::QualityTable> readQuality(const fs::path& file, int numFrames) {
  if (!fs::exists(file)) return std::nullopt;
  try {
    return pipeline::QualityTable::fromJson(io::loadJsonFile(file), file, numFrames);
  } catch (const io::FormatError&) {
    return std::nullopt;  // an unreadable or stale quality file only costs this sign
  }
}

// Savitzky-Golay's 7-frame cubic smoother: what a smooth motion (a lift, a carry, minimum
// jerk) would put at the middle frame. Its weights sum to 1.
constexpr std::array<double, 7> kSmooth7{-2 / 21.0, 3 / 21.0, 6 / 21.0, 7 / 21.0, 6 / 21.0, 3 / 21.0, -2 / 21.0};

// Jitter: how far each frame's value lies from the local cubic through its 3 neighbours on each
// side. Real hands and objects accelerate smoothly and leave almost nothing; noise and jumps
// stay. Needs the whole window.
template <typename Get>
FrameSeries jitter(int N, Get get) {
  FrameSeries out(static_cast<std::size_t>(N));
  for (int f = 3; f + 3 < N; ++f) {
    const auto centre = get(f);
    if (!centre) continue;
    auto smooth = *centre;
    smooth.setZero();
    bool complete = true;
    for (int i = -3; i <= 3 && complete; ++i) {
      const auto v = get(f + i);
      if (!v) complete = false;
      else smooth += kSmooth7[static_cast<std::size_t>(i + 3)] * *v;
    }
    if (complete) out[static_cast<std::size_t>(f)] = (*centre - smooth).norm();
  }
  return out;
}

void takeWorst(FrameSeries& into, const FrameSeries& track) {
  for (std::size_t f = 0; f < into.size() && f < track.size(); ++f)
    if (track[f] && (!into[f] || *track[f] > *into[f])) into[f] = track[f];
}

}  // namespace

double robustScale(const std::vector<double>& values, double floor) {
  if (values.empty()) return floor;
  const double m = statsOf(values).median;
  std::vector<double> dev;
  dev.reserve(values.size());
  for (const double v : values) dev.push_back(std::abs(v - m));
  return std::max(floor, 1.4826 * statsOf(dev).median);
}

SelfConsistency selfConsistency(const io::Sequence& seq, const fs::path& root, const AnnotationSet& set, const PenetrationSeries& penetration) {
  SelfConsistency out;
  const int N = seq.numFrames();
  const auto addTrack = [&](const std::string& sign, const std::string& unit, const std::string& track, FrameSeries series) {
    out.units[sign] = unit;
    auto& s = out.signs[sign];
    if (s.empty()) s.resize(static_cast<std::size_t>(N));
    takeWorst(s, series);
    out.tracks[sign][track] = std::move(series);
  };

  // SDF residuals of the objects, as the last object stage measured them.
  for (const char* folder : {io::paths::kJointPoseSolverFolder, io::paths::kObjectPoseSolverFolder}) {
    const auto q = readQuality(root / io::paths::kProcessed / folder / io::paths::kQualityRecord, N);
    if (!q) continue;
    for (const auto& obj : seq.objects) {
      FrameSeries s(static_cast<std::size_t>(N));
      for (int f = 0; f < N; ++f) s[static_cast<std::size_t>(f)] = q->get(obj.id, "rms_sdf", f);
      addTrack("sdf_residual", "mm", obj.id, std::move(s));
    }
    break;
  }

  // The 3D joints against MediaPipe's 2D detections: median over views and joints per frame.
  if (const fs::path marks = root / pipeline::kHandmarksFile; fs::exists(marks)) {
    const auto lm = pipeline::readHandLandmarks(marks, seq);
    for (int s = 0; s < 2; ++s) {
      FrameSeries series(static_cast<std::size_t>(N));
      for (int f = 0; f < N && f < lm.frames; ++f) {
        const auto& j = set.joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)];
        if (!j) continue;
        std::vector<double> d;
        for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
          const auto& c = seq.realsense[v];
          if (!c.world_from_cam || !lm.hasView(static_cast<int>(v))) continue;
          const geometry::PinholeCamera cam{c.K, *c.world_from_cam, c.width, c.height};
          for (int i = 0; i < 21; ++i)
            if (const auto& det = lm.at(static_cast<int>(v), s, f, i))
              if (const auto p = cam.projectWorld((*j)[static_cast<std::size_t>(i)])) d.push_back((p->head<2>() - *det).norm());
        }
        if (d.size() >= 21) series[static_cast<std::size_t>(f)] = statsOf(d).median;
      }
      addTrack("joint_reprojection", "px", s == 0 ? "right" : "left", std::move(series));
    }
  }

  for (int s = 0; s < 2; ++s) {
    FrameSeries mm(static_cast<std::size_t>(N));
    for (int f = 0; f < N; ++f)
      if (const auto& v = penetration[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)]) mm[static_cast<std::size_t>(f)] = *v * 1000;
    addTrack("penetration", "mm", s == 0 ? "right" : "left", std::move(mm));
  }

  // Jitter (mm from the local cubic of object centres and hand joints; deg for rotations, on
  // rotation vectors relative to the middle frame, far from the 180 deg cut).
  for (std::size_t k = 0; k < set.poses.objects.size(); ++k) {
    const auto& poses = set.poses.objects[k];
    addTrack("jitter_translation", "mm", seq.objects[k].id, jitter(N, [&](int f) -> std::optional<Eigen::Vector3d> {
               if (!poses[static_cast<std::size_t>(f)]) return std::nullopt;
               return poses[static_cast<std::size_t>(f)]->translation() * 1000;
             }));
    FrameSeries rot(static_cast<std::size_t>(N));
    for (int f = 3; f + 3 < N; ++f) {
      const auto& centre = poses[static_cast<std::size_t>(f)];
      if (!centre) continue;
      const Eigen::Matrix3d Rt = centre->linear().transpose();
      const auto series = jitter(7, [&](int i) -> std::optional<Eigen::Vector3d> {
        const auto& p = poses[static_cast<std::size_t>(f - 3 + i)];
        if (!p) return std::nullopt;
        return geometry::axisAngleFromRotation(Rt * p->linear()) * 180 / M_PI;
      });
      rot[static_cast<std::size_t>(f)] = series[3];
    }
    addTrack("jitter_rotation", "deg", seq.objects[k].id, std::move(rot));
  }
  for (int s = 0; s < 2; ++s) {
    const auto& joints = set.joints[static_cast<std::size_t>(s)];
    // The mean joint's distance: the 63 values scaled by 1/sqrt(21) give the joints' rms.
    addTrack("jitter_hand", "mm", s == 0 ? "right" : "left", jitter(N, [&](int f) -> std::optional<Eigen::Matrix<double, 63, 1>> {
               const auto& j = joints[static_cast<std::size_t>(f)];
               if (!j) return std::nullopt;
               Eigen::Matrix<double, 63, 1> v;
               for (int i = 0; i < 21; ++i) v.segment<3>(3 * i) = (*j)[static_cast<std::size_t>(i)] * 1000 / std::sqrt(21.0);
               return v;
             }));
  }

  // Each sign over its own robust spread; the floors keep a near-constant sign (all residuals
  // 0.9-1.0 mm) from calling a 1.1 mm frame an outlier.
  const std::map<std::string, double> floors{{"sdf_residual", 0.3},      {"joint_reprojection", 1.0}, {"penetration", 1.0},
                                             {"jitter_translation", 0.5}, {"jitter_rotation", 0.3},    {"jitter_hand", 0.5}};
  out.score.assign(static_cast<std::size_t>(N), 0.0);
  for (const auto& [sign, series] : out.signs) {
    std::vector<double> values;
    for (const auto& v : series)
      if (v) values.push_back(*v);
    if (values.empty()) continue;
    const double m = statsOf(values).median;
    const double scale = robustScale(values, floors.count(sign) ? floors.at(sign) : 1.0);
    for (std::size_t f = 0; f < series.size(); ++f)
      if (series[f]) out.score[f] = std::max(out.score[f], (*series[f] - m) / scale);
  }
  out.worst_frames.resize(static_cast<std::size_t>(N));
  std::iota(out.worst_frames.begin(), out.worst_frames.end(), 0);
  std::stable_sort(out.worst_frames.begin(), out.worst_frames.end(),
                   [&](int a, int b) { return out.score[static_cast<std::size_t>(a)] > out.score[static_cast<std::size_t>(b)]; });
  for (int f = 0; f < N; ++f)
    if (out.score[static_cast<std::size_t>(f)] > kFlagScore) out.flagged.push_back(f);
  return out;
}

nlohmann::json SelfConsistency::toJson(std::size_t worstCount) const {
  nlohmann::json j{{"units", units}, {"per_frame", nlohmann::json::object()}, {"score", score}, {"flag_score", kFlagScore}, {"flagged", flagged}};
  for (const auto& [sign, series] : signs) {
    nlohmann::json v = nlohmann::json::array();
    double sum = 0;
    int n = 0;
    for (const auto& x : series) {
      v.push_back(x ? nlohmann::json(*x) : nlohmann::json(nullptr));
      if (x) sum += *x, ++n;
    }
    j["per_frame"][sign] = v;
    j["mean"][sign] = n ? sum / n : 0.0;
  }
  nlohmann::json worst = nlohmann::json::array();
  for (std::size_t i = 0; i < worst_frames.size() && i < worstCount; ++i) {
    const int f = worst_frames[i];
    nlohmann::json w{{"frame", f}, {"score", score[static_cast<std::size_t>(f)]}};
    for (const auto& [sign, series] : signs)
      if (series[static_cast<std::size_t>(f)]) w[sign] = *series[static_cast<std::size_t>(f)];
    worst.push_back(w);
  }
  j["worst_frames"] = worst;
  return j;
}

}  // namespace hocap::eval
