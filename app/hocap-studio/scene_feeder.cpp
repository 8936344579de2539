#include "scene_feeder.h"

#include <QElapsedTimer>

#include "problem_guard.h"

namespace hocap::studio {

SceneFeeder::SceneFeeder(std::shared_ptr<const review::ReviewData> data, QObject* parent) : QObject(parent), data_(std::move(data)) {
  pool_.setMaxThreadCount(1);
}

SceneFeeder::~SceneFeeder() {
  {
    std::lock_guard lock(mutex_);
    pendingFrame_ = -1;
  }
  pool_.waitForDone();
}

void SceneFeeder::request(int frame, review::CloudDetail detail) {
  std::lock_guard lock(mutex_);
  pendingFrame_ = frame;
  pendingDetail_ = detail;
  if (!running_) startLocked();
}

void SceneFeeder::startLocked() {
  if (pendingFrame_ < 0) return;
  running_ = true;
  const int frame = pendingFrame_;
  const auto detail = pendingDetail_;
  pendingFrame_ = -1;
  pool_.start([this, frame, detail] {
    QElapsedTimer t;
    t.start();
    std::shared_ptr<const review::SceneFrame> scene;
    // The 3D view keeps its last frame; the Problems dock says why this one is not shown.
    views::guarded(data_->sequence().folder.string(), [&] {
      scene = std::make_shared<const review::SceneFrame>(review::buildSceneFrame(*data_, frame, detail));
    }, frame);
    lastBuildMs_ = static_cast<double>(t.nsecsElapsed()) / 1e6;
    ++built_;
    if (scene) emit sceneReady(scene, detail);
    std::lock_guard lock(mutex_);
    running_ = false;
    startLocked();
  });
}

}  // namespace hocap::studio
