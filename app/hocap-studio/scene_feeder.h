#pragma once
// Builds the 3D view's frames on a thread of its own and hands over only the newest: while
// one is being built, later requests replace each other, so the 3D view drops frames instead
// of holding the camera grid back.
#include <QObject>
#include <QThreadPool>
#include <atomic>
#include <memory>
#include <mutex>

#include "review/scene_builder.h"

namespace hocap::studio {

class SceneFeeder : public QObject {
  Q_OBJECT
 public:
  explicit SceneFeeder(std::shared_ptr<const review::ReviewData> data, QObject* parent = nullptr);
  ~SceneFeeder() override;

  void request(int frame, review::CloudDetail detail);
  int builtFrames() const { return built_; }
  double lastBuildMs() const { return lastBuildMs_; }

 signals:
  void sceneReady(std::shared_ptr<const hocap::review::SceneFrame> frame, hocap::review::CloudDetail detail);

 private:
  void startLocked();

  std::shared_ptr<const review::ReviewData> data_;
  QThreadPool pool_;
  std::mutex mutex_;
  bool running_ = false;
  int pendingFrame_ = -1;
  review::CloudDetail pendingDetail_ = review::CloudDetail::Coarse;
  std::atomic<int> built_{0};
  std::atomic<double> lastBuildMs_{0};
};

}  // namespace hocap::studio
