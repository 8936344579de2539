#pragma once
// The symmetry of an object's shape, and what it means for comparing poses: a pose T and T * S,
// for S in the object's symmetry group, show exactly the same object, so per-view estimates
// that differ by such an S agree (pose fusion), and an estimate is as wrong as its closest
// equivalent (the rotation error of the evaluation). Rotations are in the object's frame.
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace hocap::objects {

struct Symmetry {
  enum class Kind { None, Continuous, Discrete };
  Kind kind = Kind::None;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // Continuous: any angle about this unit axis
  std::vector<Eigen::Matrix3d> rotations;           // Discrete: the set (identity implied)
  bool operator==(const Symmetry&) const = default;
};

// The registry's JSON: {"kind":"none"}, {"kind":"continuous","axis":[x,y,z]},
// {"kind":"discrete","rotations":[[9 row-major values], ...]}. Throws std::invalid_argument.
nlohmann::json symmetryJson(const Symmetry& s);
Symmetry symmetryFromJson(const nlohmann::json& j);

// What a person types (`hocap objects set --symmetry`): "none"; "continuous:z" or
// "continuous:X,Y,Z" (a bottle, a can); "discrete:z:N" or "discrete:X,Y,Z:N" (N-fold about the
// axis: a box seen from above is discrete:z:2, a square prism discrete:z:4). Throws
// std::invalid_argument saying what is wrong.
Symmetry parseSymmetry(const std::string& text);
// The same text back, for lists and logs ("discrete" sets that are not N-fold about one axis
// print as "discrete (K rotations)").
std::string describeSymmetry(const Symmetry& s);

// Of the rotations equivalent to `r` (r * S), the one closest to `reference`: closed form for a
// continuous symmetry (the angle about the axis that maximises trace(reference^T r S)), the
// best of the set for a discrete one, `r` itself without symmetry.
Eigen::Matrix3d closestEquivalent(const Eigen::Matrix3d& r, const Eigen::Matrix3d& reference, const Symmetry& s);
// The angle between `a` and `b` up to the symmetry, radians in [0, pi].
double symmetricAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, const Symmetry& s);

}  // namespace hocap::objects
