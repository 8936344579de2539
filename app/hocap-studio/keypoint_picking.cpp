#include "keypoint_picking.h"

#include <QAction>
#include <QMessageBox>
#include <QStatusBar>
#include <algorithm>

#include "annotation_controller.h"
#include "eval/label_store.h"
#include "eval/object_keypoints.h"
#include "main_window.h"
#include "objects/object_registry.h"
#include "scene_view.h"

namespace hocap::studio {

KeypointPicking::KeypointPicking(MainWindow* window, QAction* action) : QObject(window), window_(window), action_(action) {
  connect(action_, &QAction::toggled, this, [this](bool on) { on ? start() : stop(); });
  connect(window_->scene(), &views::SceneView::objectPicked, this, &KeypointPicking::onPicked);
}

void KeypointPicking::uncheck() {
  const QSignalBlocker b(action_);
  action_->setChecked(false);
}

void KeypointPicking::removeLast() {
  if (!action_->isChecked() || picked_.empty()) return;
  picked_.pop_back();
  show();
}

void KeypointPicking::drop() {
  if (!action_->isChecked()) return;
  uncheck();
  window_->scene()->setPicking(false);
  object_ = -1;
  picked_.clear();
}

void KeypointPicking::start() {
  const auto data = window_->data();
  const int k = window_->annotation()->object();
  if (!data || k < 0 || k >= static_cast<int>(data->sequence().objects.size())) {
    window_->statusBar()->showMessage(QStringLiteral("Open a recording and choose an object first"), 6000);
    uncheck();
    return;
  }
  const auto& obj = data->sequence().objects[static_cast<std::size_t>(k)];
  try {
    mesh_ = io::loadMesh(obj.cleaned_mesh);
    const auto records = objects::registeredRecords({obj.id}, objects::ObjectRegistry::defaultPath());
    if (!records.count(obj.id)) throw objects::RegistryError(objects::ObjectRegistry::defaultPath(), obj.id + " is not registered: add it (Objects) first");
    picked_ = records.at(obj.id).keypoint_vertices;
  } catch (const std::exception& e) {
    QMessageBox::warning(window_, QStringLiteral("Pick keypoints"), QString::fromUtf8(e.what()));
    uncheck();
    return;
  }
  object_ = k;
  before_ = picked_;
  window_->scene()->setPicking(true);
  show();
}

void KeypointPicking::show() {
  const auto data = window_->data();
  std::vector<Eigen::Vector3d> points;
  for (int v : picked_)
    if (v >= 0 && v < static_cast<int>(mesh_.vertices.size())) points.push_back(mesh_.vertices[static_cast<std::size_t>(v)].cast<double>());
  window_->scene()->setObjectMarkers(object_, points);
  window_->statusBar()->showMessage(QStringLiteral("%1: %2 of %3 to %4 keypoints. Click a corner or logo point on it in the 3D view (drag turns the view); "
                                          "Ctrl+Backspace removes the last; Ctrl+K again saves")
                               .arg(QString::fromStdString(data->sequence().objects[static_cast<std::size_t>(object_)].id))
                               .arg(picked_.size())
                               .arg(eval::kMinObjectKeypoints)
                               .arg(eval::kMaxObjectKeypoints));
}

void KeypointPicking::onPicked(int object, const Eigen::Vector3d& point) {
  const auto data = window_->data();
  if (!action_->isChecked() || !data) return;
  if (object != object_) {
    window_->statusBar()->showMessage(QStringLiteral("That is %1; picking keypoints of %2")
                                 .arg(QString::fromStdString(data->sequence().objects[static_cast<std::size_t>(object)].id),
                                      QString::fromStdString(data->sequence().objects[static_cast<std::size_t>(object_)].id)),
                             6000);
    return;
  }
  if (picked_.size() >= static_cast<std::size_t>(eval::kMaxObjectKeypoints)) {
    window_->statusBar()->showMessage(QStringLiteral("%1 keypoints is the most; Ctrl+Backspace removes the last").arg(eval::kMaxObjectKeypoints), 6000);
    return;
  }
  const int v = eval::nearestVertex(mesh_, point);
  if (v < 0 || std::find(picked_.begin(), picked_.end(), v) != picked_.end()) return;
  picked_.push_back(v);
  show();
}

void KeypointPicking::stop() {
  const auto data = window_->data();
  window_->scene()->setPicking(false);
  window_->scene()->setObjectMarkers(-1, {});
  if (object_ < 0 || !data) return;
  const std::string id = data->sequence().objects[static_cast<std::size_t>(object_)].id;
  object_ = -1;
  if (picked_ == before_) return;
  if (const auto problem = eval::keypointCountProblem(picked_.size()); !problem.empty()) {
    QMessageBox::warning(window_, QStringLiteral("Pick keypoints"), QString::fromStdString(problem) + QStringLiteral(". Nothing was saved."));
    return;
  }
  try {
    objects::ObjectRegistry reg(objects::ObjectRegistry::defaultPath());
    // Labels name keypoints by their place in the list: new ones would give old clicks new points.
    if (eval::LabelStore(reg).hasLabelsOf(id) &&
        QMessageBox::question(window_, QStringLiteral("Pick keypoints"),
                              QStringLiteral("Label sets hold labels of %1's keypoints. They are stored by number, so the new keypoints "
                                             "would give those labels other points. Save anyway?")
                                  .arg(QString::fromStdString(id))) != QMessageBox::Yes)
      return;
    auto record = reg.find(id);
    if (!record) throw objects::RegistryError(reg.file(), id + " is not registered");
    record->keypoint_vertices = picked_;
    reg.update(*record);
    window_->statusBar()->showMessage(QStringLiteral("%1: %2 keypoints saved in the registry").arg(QString::fromStdString(id)).arg(picked_.size()), 6000);
    emit saved(QString::fromStdString(id));
  } catch (const std::exception& e) {
    QMessageBox::warning(window_, QStringLiteral("Pick keypoints"), QString::fromUtf8(e.what()));
  }
}

}  // namespace hocap::studio
