#include "eval/penetration.h"

#include "joint/joint_refiner.h"
#include "sdf/sdf_bake.h"

namespace hocap::eval {

ObjectFields::ObjectFields(const pipeline::SceneMeshes& scene, const std::filesystem::path& cacheDir) {
  grids_.reserve(static_cast<std::size_t>(scene.numObjects()));
  for (int k = 0; k < scene.numObjects(); ++k) grids_.push_back(sdf::loadOrBakeSdf(scene.object(k), sdf::BakeOptions{}, cacheDir / "sdf"));
  for (const auto& g : grids_) pointers_.push_back(&g);
}

PenetrationSeries penetrationOf(const AnnotationSet& set, const pipeline::SceneMeshes& scene, const std::vector<const sdf::SdfGrid*>& grids) {
  PenetrationSeries out;
  const int N = set.poses.num_frames;
  for (auto& s : out) s.assign(static_cast<std::size_t>(N), std::nullopt);
  for (int f = 0; f < N; ++f) {
    std::vector<const sdf::SdfGrid*> g;
    std::vector<Eigen::Isometry3d> poses;
    for (std::size_t k = 0; k < grids.size() && k < set.poses.objects.size(); ++k)
      if (const auto& p = set.poses.objects[k][static_cast<std::size_t>(f)]; p && grids[k]) g.push_back(grids[k]), poses.push_back(*p);
    if (g.empty()) continue;
    for (int s = 0; s < 2; ++s) {
      const auto v = scene.handVertices(set.poses, s, f);
      if (v.empty()) continue;
      std::vector<Eigen::Vector3d> vd;
      vd.reserve(v.size());
      for (const auto& x : v) vd.push_back(x.cast<double>());
      out[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)] = joint::penetrationDepth(vd, g, poses);
    }
  }
  return out;
}

double meanPenetration(const PenetrationSeries& series) {
  double sum = 0;
  int n = 0;
  for (const auto& s : series)
    for (const auto& v : s)
      if (v) sum += *v, ++n;
  return n ? sum / n : 0.0;
}

}  // namespace hocap::eval
