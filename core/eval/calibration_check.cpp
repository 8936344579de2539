#include "eval/calibration_check.h"

#include <filesystem>

#include "io/image_io.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <unordered_map>

namespace hocap::eval {
namespace {

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit, pointing to +z of the world
  double d = 0;                                  // n.x + d = 0
  double distance(const Eigen::Vector3d& x) const { return n.dot(x) + d; }
};

Plane leastSquares(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Plane pl;
  pl.n = es.eigenvectors().col(0);
  if (pl.n.z() < 0) pl.n = -pl.n;
  pl.d = -pl.n.dot(c);
  return pl;
}

// The dominant plane (the table fills most of the work volume): RANSAC, then least squares on
// its inliers. Fixed seed: the check gives the same figures on every run.
std::optional<Plane> tablePlane(const std::vector<Eigen::Vector3d>& pts, double tol, std::vector<Eigen::Vector3d>* inliersOut) {
  if (pts.size() < 100) return std::nullopt;
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  Plane best;
  std::size_t bestCount = 0;
  for (int it = 0; it < 300; ++it) {
    const auto& a = pts[pick(rng)];
    const auto& b = pts[pick(rng)];
    const auto& c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.z() < 0) n = -n;
    const Plane pl{n, -n.dot(a)};
    std::size_t count = 0;
    for (const auto& p : pts) count += std::abs(pl.distance(p)) < tol;
    if (count > bestCount) bestCount = count, best = pl;
  }
  if (bestCount < 50) return std::nullopt;
  std::vector<Eigen::Vector3d> in;
  for (const auto& p : pts)
    if (std::abs(best.distance(p)) < tol) in.push_back(p);
  if (inliersOut) *inliersOut = in;
  return leastSquares(in);
}

struct CellHash {
  std::size_t operator()(const Eigen::Vector3i& c) const {
    return static_cast<std::size_t>(c.x()) * 73856093u ^ static_cast<std::size_t>(c.y()) * 19349663u ^ static_cast<std::size_t>(c.z()) * 83492791u;
  }
};
using Grid = std::unordered_map<Eigen::Vector3i, std::vector<Eigen::Vector3d>, CellHash>;

Eigen::Vector3i cellOf(const Eigen::Vector3d& p, double cell) { return (p / cell).array().floor().cast<int>(); }

}  // namespace

CalibrationCheck checkCalibration(const std::vector<geometry::DepthView>& views, const std::vector<std::string>& serials) {
  CalibrationCheck out;
  const auto box = geometry::hocapWorkVolume();
  // full: every second pixel, for the neighbourhoods; clouds: one point per 5 mm, the queries.
  std::vector<std::vector<Eigen::Vector3d>> clouds(views.size()), full(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    std::vector<Eigen::Vector3f> inside;
    for (const auto& p : geometry::depthToPoints(views[i], 2))
      if (box.contains(p.cast<double>())) inside.push_back(p), full[i].push_back(p.cast<double>());
    for (const auto& p : geometry::voxelDownsample(inside, 0.005)) clouds[i].push_back(p.cast<double>());
  }
  // Each camera's table plane, and the consensus plane of all their inliers together.
  constexpr double kTol = 0.006;
  std::vector<std::optional<Plane>> planes(views.size());
  std::vector<Eigen::Vector3d> all;
  for (std::size_t i = 0; i < views.size(); ++i) {
    std::vector<Eigen::Vector3d> in;
    planes[i] = tablePlane(clouds[i], kTol, &in);
    if (planes[i]) all.insert(all.end(), in.begin(), in.end());
    out.planes.push_back({serials[i], planes[i].has_value(), 0, 0, in.size()});
  }
  std::vector<std::string> suspects;
  if (!all.empty()) {
    // The median plane resists one bumped camera better than the pooled fit: use the pooled
    // fit's centre and each camera's offset there, then measure against the median offset.
    const Plane consensus = leastSquares(all);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : all) centre += p;
    centre /= static_cast<double>(all.size());
    std::vector<double> offsets;
    for (std::size_t i = 0; i < views.size(); ++i)
      if (planes[i]) offsets.push_back(planes[i]->distance(centre));
    std::vector<double> sorted = offsets;
    std::sort(sorted.begin(), sorted.end());
    const double medianOffset = sorted[sorted.size() / 2];
    for (std::size_t i = 0; i < views.size(); ++i) {
      if (!planes[i]) continue;
      auto& cp = out.planes[i];
      cp.angle_deg = std::acos(std::clamp(planes[i]->n.dot(consensus.n), -1.0, 1.0)) * 180 / M_PI;
      cp.offset_mm = (planes[i]->distance(centre) - medianOffset) * 1000;
      if (cp.angle_deg > kPlaneAngleLimitDeg || std::abs(cp.offset_mm) > kPlaneOffsetLimitMm) suspects.push_back(cp.serial);
    }
  }
  // Pairs: each of a's points against the local plane of b's points within 1 cm (a 1 cm hash
  // grid, 27 cells): point-to-plane, so the two clouds' different sampling does not count.
  constexpr double kCell = 0.01;
  std::vector<Grid> grids(views.size());
  for (std::size_t i = 0; i < views.size(); ++i)
    for (const auto& p : full[i]) grids[i][cellOf(p, kCell)].push_back(p);
  std::map<std::string, int> badPairs;
  for (std::size_t a = 0; a < views.size(); ++a)
    for (std::size_t b = a + 1; b < views.size(); ++b) {
      std::vector<double> d;
      for (const auto& p : clouds[a]) {
        const Eigen::Vector3i c = cellOf(p, kCell);
        std::vector<Eigen::Vector3d> near;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              const auto it = grids[b].find(c + Eigen::Vector3i(dx, dy, dz));
              if (it == grids[b].end()) continue;
              for (const auto& q : it->second)
                if ((p - q).squaredNorm() < kCell * kCell) near.push_back(q);
            }
        if (near.size() < 8) continue;
        d.push_back(std::abs(leastSquares(near).distance(p)));
      }
      CameraPair pr{serials[a], serials[b], 0, clouds[a].empty() ? 0 : static_cast<double>(d.size()) / static_cast<double>(clouds[a].size())};
      if (!d.empty()) {
        std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
        pr.median_mm = d[d.size() / 2] * 1000;
      }
      if (pr.overlap > 0.05 && pr.median_mm > kPairLimitMm) ++badPairs[pr.a], ++badPairs[pr.b];
      out.pairs.push_back(pr);
    }
  // A camera in more than half of the bad pairs is suspect even when its plane looks right.
  for (const auto& [serial, n] : badPairs)
    if (n * 2 > static_cast<int>(views.size()) - 1 && std::find(suspects.begin(), suspects.end(), serial) == suspects.end()) suspects.push_back(serial);
  out.suspects = suspects;
  return out;
}

nlohmann::json CalibrationCheck::toJson() const {
  nlohmann::json j{{"cameras", nlohmann::json::array()}, {"pairs", nlohmann::json::array()}, {"suspects", suspects},
                   {"limits", {{"plane_angle_deg", kPlaneAngleLimitDeg}, {"plane_offset_mm", kPlaneOffsetLimitMm}, {"pair_median_mm", kPairLimitMm}}}};
  for (const auto& p : planes)
    j["cameras"].push_back({{"serial", p.serial}, {"table_found", p.found}, {"plane_angle_deg", p.angle_deg}, {"plane_offset_mm", p.offset_mm}, {"inliers", p.inliers}});
  for (const auto& p : pairs) j["pairs"].push_back({{"a", p.a}, {"b", p.b}, {"median_mm", p.median_mm}, {"overlap", p.overlap}});
  return j;
}

CalibrationCheck checkCalibration(const io::Sequence& seq, int frame) {
  std::vector<cv::Mat> depth;
  std::vector<geometry::DepthView> views;
  std::vector<std::string> serials;
  depth.reserve(seq.realsense.size());  // views point into it
  for (const auto& c : seq.realsense) {
    const auto file = seq.depthPath(c.serial, frame);
    if (!c.world_from_cam || !std::filesystem::exists(file)) continue;
    depth.push_back(io::readDepthImage(file));
    views.push_back({&depth.back(), nullptr, -1, geometry::PinholeCamera{c.K, *c.world_from_cam, c.width, c.height}});
    serials.push_back(c.serial);
  }
  return checkCalibration(views, serials);
}

}  // namespace hocap::eval
