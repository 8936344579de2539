#pragma once
// Decodes camera feeds ahead of the playback cursor on background threads, so the UI thread
// only paints finished images (the grid never waits on a JPEG). Work is one (frame, view) at a
// time: both cores share the nine views of the frame asked for first, which is what keeps a
// random jump short, and the frames ahead fill in behind it. Frames far from the cursor are
// evicted; a request moves the queue, so stale prefetches are dropped, never waited for.
#include <QImage>
#include <QObject>
#include <QThreadPool>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "review/review_data.h"
#include "review/view_frame.h"

namespace hocap::views {

// A frame's feeds as the grid shows them.
struct GridFrame {
  int frame = -1;
  std::vector<QImage> images;   // per view; null where the image could not be read
  std::vector<QString> errors;  // per view; empty = fine
  double decodeMs = 0;          // total decode time of the frame's views (all threads)
};

// A composed feed as the grid paints it (32-bit pixels, the backing store's format).
QImage toDisplayImage(const cv::Mat& bgr);

class FramePrefetcher : public QObject {
  Q_OBJECT
 public:
  FramePrefetcher(std::shared_ptr<const review::ReviewData> data, int threads = 2, QObject* parent = nullptr);
  ~FramePrefetcher() override;

  // What is drawn; changing it drops the cache (the next request decodes again).
  void setLayers(review::Layers layers);
  review::Layers layers() const { return layers_; }
  // 1, 2, 4 or 8: the grid shows feeds at 1/2, an enlarged feed at full size.
  void setReduce(int view, int reduce);
  int reduce(int view) const;
  void setCapacity(int frames);  // frames kept decoded (at least ahead + 2)
  int capacity() const;
  void clear();                  // drops every decoded frame (the jump benchmark starts cold)

  // Frame `frame` first, then `ahead` frames in `direction`. Returns true if it is ready now.
  bool request(int frame, int ahead = 8, int direction = 1);
  bool isReady(int frame) const;
  // Ready frames only (empty pointer otherwise).
  std::shared_ptr<const GridFrame> frame(int frame) const;

 signals:
  void frameReady(int frame);  // queued to the receiver's thread

 private:
  struct Slot {
    std::shared_ptr<GridFrame> grid;
    int pending = 0;                 // views not decoded yet
    std::set<int> queuedOrRunning;  // views a worker has taken
    std::vector<bool> done;          // views decoded (each counts once)
  };
  void work();
  void evictLocked();
  int defaultReduce(int view) const;

  std::shared_ptr<const review::ReviewData> data_;
  review::Layers layers_ = review::kMasks | review::kKeypoints | review::kMeshes;
  std::vector<int> reduce_;
  int capacity_ = 48;
  int cursor_ = 0;
  int generation_ = 0;  // bumped when layers or sizes change: results of older work are dropped

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<int, Slot> slots_;
  std::deque<std::pair<int, int>> queue_;  // (frame, view)
  bool stop_ = false;
  QThreadPool pool_;
};

}  // namespace hocap::views
