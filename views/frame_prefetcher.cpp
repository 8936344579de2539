#include "frame_prefetcher.h"

#include <QElapsedTimer>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "problem_guard.h"

namespace hocap::views {

// 32-bit pixels (B, G, R, 255 in memory = Format_RGB32): what the backing store holds, so the
// UI thread paints without converting every pixel of nine feeds each frame.
QImage toDisplayImage(const cv::Mat& bgr) {
  if (bgr.empty()) return {};
  QImage image(bgr.cols, bgr.rows, QImage::Format_RGB32);
  cv::Mat wrap(bgr.rows, bgr.cols, CV_8UC4, image.bits(), static_cast<std::size_t>(image.bytesPerLine()));
  cv::cvtColor(bgr, wrap, cv::COLOR_BGR2BGRA);
  return image;
}

FramePrefetcher::FramePrefetcher(std::shared_ptr<const review::ReviewData> data, int threads, QObject* parent)
    : QObject(parent), data_(std::move(data)) {
  for (int v = 0; v < data_->numViews(); ++v) reduce_.push_back(defaultReduce(v));
  threads = std::max(1, threads);
  pool_.setMaxThreadCount(threads);
  for (int t = 0; t < threads; ++t) pool_.start([this] { work(); });
}

FramePrefetcher::~FramePrefetcher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  pool_.waitForDone();
}

// Grid tiles are about 320 px wide on a 1920 px screen: RealSense 640 at 1/2, the HoloLens'
// 1280 at 1/4.
int FramePrefetcher::defaultReduce(int view) const {
  const int w = data_->camera(view).width;
  return w >= 1200 ? 4 : w >= 600 ? 2 : 1;
}

void FramePrefetcher::setLayers(review::Layers layers) {
  std::lock_guard lock(mutex_);
  if (layers == layers_) return;
  layers_ = layers;
  ++generation_;
  slots_.clear();
  queue_.clear();
}

void FramePrefetcher::setReduce(int view, int reduce) {
  std::lock_guard lock(mutex_);
  if (reduce <= 0) reduce = defaultReduce(view);
  if (reduce_[static_cast<std::size_t>(view)] == reduce) return;
  reduce_[static_cast<std::size_t>(view)] = reduce;
  ++generation_;
  slots_.clear();
  queue_.clear();
}

int FramePrefetcher::reduce(int view) const {
  std::lock_guard lock(mutex_);
  return reduce_[static_cast<std::size_t>(view)];
}

void FramePrefetcher::setCapacity(int frames) {
  std::lock_guard lock(mutex_);
  capacity_ = std::max(4, frames);
  evictLocked();
}

int FramePrefetcher::capacity() const {
  std::lock_guard lock(mutex_);
  return capacity_;
}

void FramePrefetcher::clear() {
  std::lock_guard lock(mutex_);
  ++generation_;
  slots_.clear();
  queue_.clear();
}

bool FramePrefetcher::request(int frame, int ahead, int direction) {
  const int n = data_->numFrames();
  if (n <= 0) return false;
  frame = std::clamp(frame, 0, n - 1);
  bool readyNow = false;
  {
    std::lock_guard lock(mutex_);
    cursor_ = frame;
    queue_.clear();  // what is not started yet is re-planned from the new cursor
    // Never round the end of a short sequence back onto frames already planned.
    ahead = std::max(0, std::min({ahead, capacity_ - 2, n - 1}));
    for (int i = 0; i <= ahead; ++i) {
      const int f = ((frame + direction * i) % n + n) % n;
      auto& slot = slots_[f];
      if (!slot.grid) {
        slot.grid = std::make_shared<GridFrame>();
        slot.grid->frame = f;
        slot.grid->images.resize(static_cast<std::size_t>(data_->numViews()));
        slot.grid->errors.resize(static_cast<std::size_t>(data_->numViews()));
        slot.pending = data_->numViews();
        slot.done.assign(static_cast<std::size_t>(data_->numViews()), false);
      }
      if (i == 0) readyNow = slot.pending == 0;
      for (int v = 0; v < data_->numViews(); ++v)
        if (!slot.done[static_cast<std::size_t>(v)] && !slot.queuedOrRunning.count(v)) queue_.emplace_back(f, v);
    }
    evictLocked();
  }
  wake_.notify_all();
  return readyNow;
}

bool FramePrefetcher::isReady(int frame) const {
  std::lock_guard lock(mutex_);
  const auto it = slots_.find(frame);
  return it != slots_.end() && it->second.pending == 0;
}

std::shared_ptr<const GridFrame> FramePrefetcher::frame(int frame) const {
  std::lock_guard lock(mutex_);
  const auto it = slots_.find(frame);
  if (it == slots_.end() || it->second.pending != 0) return {};
  return it->second.grid;
}

// Frames farthest from the cursor go first; frames being decoded stay (their slot is needed).
void FramePrefetcher::evictLocked() {
  const int n = std::max(1, data_->numFrames());
  while (static_cast<int>(slots_.size()) > capacity_) {
    auto worst = slots_.end();
    int worstDistance = -1;
    for (auto it = slots_.begin(); it != slots_.end(); ++it) {
      if (!it->second.queuedOrRunning.empty()) continue;
      const int d = std::abs(it->first - cursor_);
      const int distance = std::min(d, n - d);
      if (distance > worstDistance) worst = it, worstDistance = distance;
    }
    if (worst == slots_.end()) return;
    slots_.erase(worst);
  }
}

void FramePrefetcher::work() {
  for (;;) {
    int frame = 0, view = 0, reduce = 1, generation = 0;
    review::Layers layers = 0;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      std::tie(frame, view) = queue_.front();
      queue_.pop_front();
      auto it = slots_.find(frame);
      if (it == slots_.end() || it->second.queuedOrRunning.count(view) || it->second.done[static_cast<std::size_t>(view)]) continue;
      it->second.queuedOrRunning.insert(view);
      reduce = reduce_[static_cast<std::size_t>(view)];
      layers = layers_;
      generation = generation_;
    }
    QElapsedTimer timer;
    timer.start();
    // A worker must never take the application down: whatever throws becomes the tile's error.
    review::ViewFrame vf;
    QImage image;
    try {
      vf = review::readViewFrame(*data_, view, frame, reduce, layers);
      image = toDisplayImage(review::composeViewFrame(vf, layers));
    } catch (const std::exception& e) {
      vf.error = std::string("cannot be shown: ") + e.what();
    } catch (...) {
      vf.error = "cannot be shown: an unknown error";
    }
    if (image.isNull() && vf.error.empty()) vf.error = "nothing to show";
    // The tile says it; the Problems dock lists each file (what failed outside the readers
    // under the view's folder).
    for (const auto& p : vf.problems) ProblemReporter::instance().report(p);
    if (!vf.error.empty() && vf.problems.empty() && std::filesystem::is_directory(data_->sequence().cameraDir(data_->camera(view).serial)))
      ProblemReporter::instance().report({data_->sequence().cameraDir(data_->camera(view).serial).string(), vf.error, frame});
    const double ms = static_cast<double>(timer.nsecsElapsed()) / 1e6;
    bool complete = false;
    {
      std::lock_guard lock(mutex_);
      if (generation != generation_) continue;  // layers or sizes changed meanwhile
      auto it = slots_.find(frame);
      if (it == slots_.end()) continue;
      auto& slot = it->second;
      slot.queuedOrRunning.erase(view);
      if (slot.done[static_cast<std::size_t>(view)]) continue;
      slot.done[static_cast<std::size_t>(view)] = true;
      slot.grid->images[static_cast<std::size_t>(view)] = std::move(image);
      slot.grid->errors[static_cast<std::size_t>(view)] = QString::fromStdString(vf.error);
      slot.grid->decodeMs += ms;
      complete = --slot.pending == 0;
    }
    if (complete) emit frameReady(frame);
  }
}

}  // namespace hocap::views
