#include "pipeline/hand_landmarks.h"

#include <cmath>

#include "io/format_error.h"
#include "io/npz.h"

namespace hocap::pipeline {

HandLandmarks readHandLandmarks(const std::filesystem::path& path, const io::Sequence& seq) {
  if (!std::filesystem::exists(path)) throw io::FormatError(path, "no hand landmarks: import mp_handmarks_results.npz first");
  const auto archive = io::readNpz(path);
  HandLandmarks out;
  out.frames = seq.numFrames();
  const auto N = static_cast<std::size_t>(out.frames);
  out.views.resize(seq.realsense.size());
  for (std::size_t v = 0; v < seq.realsense.size(); ++v) {
    const auto& serial = seq.realsense[v].serial;
    const auto* array = archive.find(serial);
    if (!array) {
      out.problems.push_back(path.string() + ": no key for camera " + serial);
      continue;
    }
    if (array->shape != std::vector<std::size_t>{2, N, 21, 2}) {
      out.problems.push_back(path.string() + ":" + serial + ": shape " + array->shapeString() + ", expected (2, " +
                             std::to_string(N) + ", 21, 2)");
      continue;
    }
    std::vector<double> values;
    try {
      values = array->asDoubles();
    } catch (const std::exception& e) {
      out.problems.push_back(path.string() + ":" + serial + ": " + e.what());
      continue;
    }
    auto& view = out.views[v];
    view.assign(2, std::vector<std::vector<std::optional<Eigen::Vector2d>>>(N, std::vector<std::optional<Eigen::Vector2d>>(21)));
    for (std::size_t s = 0; s < 2; ++s)
      for (std::size_t f = 0; f < N; ++f)
        for (std::size_t j = 0; j < 21; ++j) {
          const std::size_t i = ((s * N + f) * 21 + j) * 2;
          const double u = values[i], w = values[i + 1];
          // -1 (either coordinate) is HO-Cap's "missing"; NaN can come from float arrays.
          if (!std::isfinite(u) || !std::isfinite(w) || u == -1 || w == -1) continue;
          view[s][f][j] = Eigen::Vector2d(u, w);
        }
  }
  return out;
}

}  // namespace hocap::pipeline
