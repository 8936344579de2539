#pragma once
// Picking an object's keypoints in the 3D view (Validation > Pick object keypoints): the 4 to 8
// vertices of its cleaned mesh that labels are placed on (corners, logo points a person finds
// easily), clicked on the posed object and saved in the object registry when picking ends.
#include <Eigen/Core>
#include <QObject>
#include <vector>

#include "io/mesh_io.h"

class QAction;

namespace hocap::studio {

class MainWindow;

class KeypointPicking : public QObject {
  Q_OBJECT
 public:
  // `action`: the checkable menu action that starts picking and, unchecked, saves.
  KeypointPicking(MainWindow* window, QAction* action);

  void removeLast();  // the last pick, while picking
  void drop();        // another recording: the picks were on this one's mesh

 signals:
  void saved(const QString& objectId);

 private:
  void start();
  void stop();
  void show();
  void onPicked(int object, const Eigen::Vector3d& point);
  void uncheck();  // the action off without saving

  MainWindow* window_;
  QAction* action_;
  int object_ = -1;                     // the object whose keypoints are being picked
  std::vector<int> picked_, before_;    // its cleaned mesh's vertex ids
  io::TriangleMesh mesh_;
};

}  // namespace hocap::studio
