#include "concurrency/parallel_for.h"
#include "detect/multi_view_segmenter.h"

#include <algorithm>
#include <atomic>
#include <thread>

namespace hocap::detect {

MultiViewSegmenter::MultiViewSegmenter(const std::vector<geometry::PinholeCamera>& cameras, int numObjects, SegmenterParams params,
                                       std::vector<double> objectRadiiM)
    : started_(cameras.size(), 0), ok_(cameras.size(), 0), K_(numObjects) {
  for (const auto& c : cameras) views_.emplace_back(c, numObjects, params, objectRadiiM);
}

void MultiViewSegmenter::step(const Frame& frame, int threads) {
  const int V = static_cast<int>(views_.size());
  errors_.assign(views_.size(), std::string());
  concurrency::parallelFor(V, threads, [&](int v) {
    try {
      run(v, frame);
    } catch (const std::exception& e) {  // an OpenCV error on odd input costs this view's frame
      ok_[static_cast<std::size_t>(v)] = 0;
      errors_[static_cast<std::size_t>(v)] = e.what();
    }
  });
  share(frame);
}

void MultiViewSegmenter::run(int v, const Frame& frame) {
  const auto u = static_cast<std::size_t>(v);
  ok_[u] = !frame.bgr[u].empty() && !frame.depth[u].empty();
  if (!ok_[u]) return;
  if (!started_[u]) {
    const auto none = std::vector<std::vector<Eigen::Vector2d>>(static_cast<std::size_t>(K_));
    views_[u].start(frame.bgr[u], frame.depth[u], u < frame.seeds.size() ? frame.seeds[u] : none);
    started_[u] = 1;
    return;
  }
  views_[u].next(frame.bgr[u], frame.depth[u]);
  if (u < frame.seeds.size())  // a later prompt: its objects start afresh here
    for (int k = 0; k < K_ && k < static_cast<int>(frame.seeds[u].size()); ++k)
      if (!frame.seeds[u][static_cast<std::size_t>(k)].empty()) views_[u].prompt(k, frame.seeds[u][static_cast<std::size_t>(k)]);
}

void MultiViewSegmenter::share(const Frame& frame) {
  const int V = static_cast<int>(views_.size());
  for (int k = 0; k < K_; ++k) {
    std::vector<char> clickedHere(static_cast<std::size_t>(V), 0);
    if (static_cast<std::size_t>(k) < frame.clicked.size())
      for (int v : frame.clicked[static_cast<std::size_t>(k)]) clickedHere[static_cast<std::size_t>(v)] = 1;
    const bool promptFrame = std::find(clickedHere.begin(), clickedHere.end(), 1) != clickedHere.end();
    std::vector<Eigen::Vector3f> seen;
    std::vector<int> extend;
    for (int v = 0; v < V; ++v) {
      if (!ok_[static_cast<std::size_t>(v)]) continue;
      const auto& s = views_[static_cast<std::size_t>(v)];
      const bool source = promptFrame ? clickedHere[static_cast<std::size_t>(v)] != 0 : !s.lost(k);
      if (!source) extend.push_back(v);
      else {
        const auto pts = s.objectPoints(k);
        seen.insert(seen.end(), pts.begin(), pts.end());
      }
    }
    if (seen.empty()) continue;
    for (int v : extend) views_[static_cast<std::size_t>(v)].reacquire(k, seen);
  }
}

}  // namespace hocap::detect
