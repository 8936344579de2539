#pragma once
// The stand-in hand: a procedural hand built in MANO's structure, since MANO's licensed files
// cannot be shipped. 778 vertices and 1538 faces forming one surface open at the wrist along
// the same 16 vertices that HO-Cap's 14 wrist faces close; fingertips at MANO's vertex ids;
// 16 joints in MANO's kinematic tree (index, middle, little, ring, thumb); skinning weights,
// shape and pose blend shapes, and an orthonormal 45-component PCA basis. Written in MANO's
// pickle layout, it is loaded back through the same loader and kinematics as a real MANO file.
#include <Eigen/Core>
#include <filesystem>

#include "hands/mano_model.h"

namespace hocap::synth {

// Deterministic: the same side always gives the same model.
hands::ManoModel makeStandinHand(hands::HandSide side);

// MANO's pickle layout (protocol 2, as the MANO release), written atomically.
void writeManoPickle(const std::filesystem::path& path, const hands::ManoModel& model);

// Axis-angle of the 15 finger joints for a grasp: `curl` 0 (flat) to 1 (fist), `spread`
// fans the fingers; the thumb opposes with `thumbOpposition`. Returns the 45 PCA coefficients
// for this model (its basis is orthonormal, so the map is its transpose).
Eigen::Matrix<double, 45, 1> graspCoefficients(const hands::ManoModel& model, double curl, double spread,
                                               double thumbOpposition);

}  // namespace hocap::synth
