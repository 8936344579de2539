#pragma once
// Object initialisation without any pose estimator (the fix for HO-Cap's annotation issue #2:
// an object absent from frame 0 got wrong poses): a global search over rotations about the
// centroid of the object's fused, segmented points, each scored by the SDF loss, the best few
// refined by SdfTracker.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sdf/sdf_grid.h"

namespace hocap::objects {

struct GlobalInitResult {
  bool ok = false;
  std::string reason;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  double rms_sdf_m = 0;
};

// `directions` axes on a Fibonacci sphere times `turns` rotations about each: the search grid.
GlobalInitResult globalInitialise(const std::vector<Eigen::Vector3f>& worldPoints, const sdf::SdfGrid& grid, int directions = 64,
                                  int turns = 12);

}  // namespace hocap::objects
