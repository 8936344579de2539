#include "eval/errors_2d.h"

#include <algorithm>
#include <cmath>

#include "geometry/pinhole_camera.h"

namespace hocap::eval {

ErrorStats statsOf(const std::vector<double>& values) {
  ErrorStats s;
  s.n = values.size();
  if (values.empty()) return s;
  double sum = 0, sq = 0;
  for (const double v : values) sum += v, sq += v * v;
  s.mean = sum / static_cast<double>(s.n);
  s.std = std::sqrt(std::max(0.0, sq / static_cast<double>(s.n) - s.mean * s.mean));
  std::vector<double> sorted = values;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(s.n / 2), sorted.end());
  s.median = sorted[s.n / 2];
  return s;
}

Errors2D measure2D(const io::Sequence& seq, const Reference2D& reference, const AnnotationSet& estimate) {
  Errors2D out;
  const auto N = static_cast<std::size_t>(seq.numFrames());
  const auto track = [&](const std::string& name) -> TrackErrors& {
    auto& t = out.tracks[name];
    if (t.by_frame.empty()) t.by_frame.resize(N);
    return t;
  };
  for (const char* name : {"object", "right", "left"}) track(name);
  for (const auto& img : reference.images) {
    const auto& c = seq.realsense[static_cast<std::size_t>(img.view)];
    if (!c.world_from_cam) continue;
    const geometry::PinholeCamera cam{c.K, *c.world_from_cam, c.width, c.height};
    const auto f = static_cast<std::size_t>(img.frame);
    // One labelled point set against the same points of the estimate (world), into the tracks.
    const auto compare = [&](const Points2D& labelled, const std::vector<Eigen::Vector3d>* world, const std::string& id, const char* pooled,
                             int side) {
      Points2D projected(labelled.size());
      std::vector<TrackErrors*> into{&track(id)};
      if (id != pooled) into.push_back(&track(pooled));
      double sum = 0;
      int n = 0;
      for (std::size_t i = 0; i < labelled.size(); ++i) {
        if (!labelled[i]) continue;
        if (!world) {
          for (auto* t : into) ++t->missing;
          continue;
        }
        const auto p = cam.projectWorld((*world)[i]);
        if (!p) continue;
        projected[i] = p->head<2>();
        const double e = (*projected[i] - *labelled[i]).norm();
        for (auto* t : into) t->values.push_back(e), t->by_frame[f].push_back(e);
        sum += e, ++n;
      }
      if (n > 0) out.images.push_back({img.view, img.frame, id, sum / n});
      if (side >= 0 && world) out.pck[static_cast<std::size_t>(side)].add(normalisedJointDistances(projected, labelled));
    };
    for (std::size_t k = 0; k < img.objects.size(); ++k) {
      if (img.objects[k].empty()) continue;
      std::vector<Eigen::Vector3d> world;
      const auto& pose = k < estimate.poses.objects.size() ? estimate.poses.objects[k][f] : std::nullopt;
      if (pose)
        for (const auto& x : reference.object_keypoints[k]) world.push_back(*pose * x);
      compare(img.objects[k], pose ? &world : nullptr, seq.objects[k].id, "object", -1);
    }
    for (int s = 0; s < 2; ++s) {
      const auto& labelled = img.hands[static_cast<std::size_t>(s)];
      if (labelled.empty()) continue;
      const auto& j = estimate.joints[static_cast<std::size_t>(s)][f];
      std::vector<Eigen::Vector3d> world;
      if (j) world.assign(j->begin(), j->end());
      const char* side = s == 0 ? "right" : "left";
      compare(labelled, j ? &world : nullptr, side, side, s);
    }
  }
  return out;
}

}  // namespace hocap::eval
