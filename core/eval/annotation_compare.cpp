#include "eval/annotation_compare.h"

#include <algorithm>
#include <numeric>

#include "eval/pose_metrics.h"

namespace hocap::eval {

AnnotationComparison compareAnnotations(const io::Sequence& seq, const pipeline::SceneMeshes& scene, const AnnotationSet& a,
                                        const AnnotationSet& b) {
  AnnotationComparison out;
  const int N = seq.numFrames();
  out.frame_difference.assign(static_cast<std::size_t>(N), 0.0);
  for (std::size_t k = 0; k < seq.objects.size() && k < a.poses.objects.size() && k < b.poses.objects.size(); ++k) {
    const auto pts = modelSubsample(scene.object(static_cast<int>(k)).vertices, 1000);
    auto& t = out.tracks[seq.objects[k].id];
    for (const char* m : {"rot_deg", "trans_mm", "add_mm"}) t[m].assign(static_cast<std::size_t>(N), std::nullopt);
    for (int f = 0; f < N; ++f) {
      const auto& pa = a.poses.objects[k][static_cast<std::size_t>(f)];
      const auto& pb = b.poses.objects[k][static_cast<std::size_t>(f)];
      if (!pa || !pb) continue;
      t["rot_deg"][static_cast<std::size_t>(f)] = rotationErrorDeg(*pa, *pb);
      t["trans_mm"][static_cast<std::size_t>(f)] = translationError(*pa, *pb) * 1000;
      const double add = addError(pts, *pa, *pb) * 1000;
      t["add_mm"][static_cast<std::size_t>(f)] = add;
      out.frame_difference[static_cast<std::size_t>(f)] = std::max(out.frame_difference[static_cast<std::size_t>(f)], add);
    }
  }
  for (int s = 0; s < 2; ++s) {
    auto& series = out.tracks[s == 0 ? "right" : "left"]["mpjpe_mm"];
    series.assign(static_cast<std::size_t>(N), std::nullopt);
    for (int f = 0; f < N; ++f) {
      const auto& ja = a.joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)];
      const auto& jb = b.joints[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)];
      if (!ja || !jb) continue;
      double e = 0;
      for (std::size_t i = 0; i < 21; ++i) e += ((*ja)[i] - (*jb)[i]).norm() * 1000 / 21;
      series[static_cast<std::size_t>(f)] = e;
      out.frame_difference[static_cast<std::size_t>(f)] = std::max(out.frame_difference[static_cast<std::size_t>(f)], e);
    }
  }
  out.worst_frames.resize(static_cast<std::size_t>(N));
  std::iota(out.worst_frames.begin(), out.worst_frames.end(), 0);
  std::stable_sort(out.worst_frames.begin(), out.worst_frames.end(), [&](int x, int y) {
    return out.frame_difference[static_cast<std::size_t>(x)] > out.frame_difference[static_cast<std::size_t>(y)];
  });
  return out;
}

nlohmann::json AnnotationComparison::toJson(std::size_t worstCount) const {
  nlohmann::json j{{"tracks", nlohmann::json::object()}, {"frame_difference_mm", frame_difference}};
  for (const auto& [track, metrics] : tracks)
    for (const auto& [metric, series] : metrics) {
      std::vector<double> v;
      for (const auto& x : series)
        if (x) v.push_back(*x);
      nlohmann::json s{{"frames", v.size()}};
      if (!v.empty()) {
        std::sort(v.begin(), v.end());
        s["mean"] = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
        s["median"] = v[v.size() / 2];
        s["max"] = v.back();
      }
      j["tracks"][track][metric] = s;
    }
  nlohmann::json worst = nlohmann::json::array();
  for (std::size_t i = 0; i < worst_frames.size() && i < worstCount; ++i)
    worst.push_back({{"frame", worst_frames[i]}, {"difference_mm", frame_difference[static_cast<std::size_t>(worst_frames[i])]}});
  j["worst_frames"] = worst;
  return j;
}

}  // namespace hocap::eval
