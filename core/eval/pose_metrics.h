#pragma once
// The object pose measures of the BOP and HO-Cap benchmarks: ADD (mean distance of the model's
// points under the two poses), ADD-S (to the nearest point, for symmetric objects), the area
// under their accuracy curve up to 0.1 m, and rotation/translation errors.
#include <Eigen/Geometry>
#include <vector>

#include "objects/object_symmetry.h"

namespace hocap::eval {

double addError(const std::vector<Eigen::Vector3d>& modelPoints, const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth);
// Brute force over the points given: callers pass a subsample (modelSubsample) of a large mesh.
double addsError(const std::vector<Eigen::Vector3d>& modelPoints, const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth);
// Every `stride`-th vertex so that at most `maxPoints` are left, in file order (deterministic).
std::vector<Eigen::Vector3d> modelSubsample(const std::vector<Eigen::Vector3f>& vertices, std::size_t maxPoints);

// Area under accuracy(threshold) for thresholds 0..maxThreshold, as a percentage (100 = every
// error is 0). The curve is integrated exactly: accuracy is a step function of the threshold.
double accuracyAuc(const std::vector<double>& errors, double maxThreshold = 0.1);

// Up to the object's symmetry: a bottle turned about its axis has no rotation error.
double rotationErrorDeg(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth, const objects::Symmetry& s = {});
double translationError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth);  // m

}  // namespace hocap::eval
