#pragma once
// The MANO hand model (Romero et al., "Embodied Hands", 2017) loaded from the user's
// MANO_RIGHT.pkl / MANO_LEFT.pkl, and its forward pass with the settings HO-Cap uses through
// manopth: 45 full-rank PCA pose components, flat_hand_mean false (hands_mean is added), no
// centring, translation added last so the wrist ends at J0(beta) + t. Units are the model's
// (metres); manopth's x1000 and HO-Cap's /1000 cancel out.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>

namespace hocap::hands {

enum class HandSide { Right, Left };
std::string sideName(HandSide side);  // "right", "left" as HO-Cap's meta.yaml names them

inline constexpr int kManoVertices = 778;
inline constexpr int kManoJoints = 16;        // kinematic joints: wrist + 5 fingers x 3
inline constexpr int kManoOutputJoints = 21;  // + 5 fingertips, MediaPipe order
inline constexpr int kManoFaces = 1538;       // MANO's own mesh
inline constexpr int kManoClosedFaces = 1552; // with HO-Cap's 14 faces closing the wrist
inline constexpr int kManoShapes = 10;        // betas
inline constexpr int kManoPcaComponents = 45;
inline constexpr int kManoPoseBlends = 135;   // 15 joints x 9 entries of (R - I)
inline constexpr int kManoPoseSize = 51;      // global axis-angle 3, PCA 45, translation 3

// Fingertip vertices (thumb, index, middle, ring, little), as HO-Cap samples them.
std::array<int, 5> manoFingertipVertices(HandSide side);
// Output joint i is joint kManoToMediaPipe[i] of [16 kinematic joints, 5 tips]: wrist, then
// thumb, index, middle, ring, little, each mcp, pip, dip, tip.
inline constexpr std::array<int, 21> kManoToMediaPipe = {0, 13, 14, 15, 16, 1, 2, 3, 17, 4, 5,
                                                         6, 18, 10, 11, 12, 19, 7, 8, 9, 20};

template <typename T>
using RowMatrixX3 = Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct ManoModel {
  HandSide side = HandSide::Right;
  std::filesystem::path source;
  RowMatrixX3<double> vTemplate;    // 778 x 3, the mean hand in the zero pose
  Eigen::MatrixXd shapeDirs;        // 2334 x 10; row 3*v + axis (shapedirs 778x3x10)
  Eigen::MatrixXd poseDirs;         // 2334 x 135 (posedirs 778x3x135)
  Eigen::MatrixXd jRegressor;       // 16 x 778, dense (the file's csc_matrix, expanded)
  Eigen::MatrixXd weights;          // 778 x 16 skinning weights
  RowMatrixX3<int> faces;           // 1552 x 3: MANO's 1538, then the 14 wrist faces
  std::array<int, kManoJoints> parents{};  // parent of each joint; -1 for the wrist
  Eigen::MatrixXd handsComponents;  // 45 x 45, rows are the PCA components
  Eigen::VectorXd handsMean;        // 45, the mean finger pose (axis-angle)
};

// Reads a MANO pickle; every key's shape is checked, and a file of another layout gives a
// FormatError naming the file and the key.
ManoModel loadManoModel(const std::filesystem::path& path, HandSide side);

template <typename T>
struct ManoOutputT {
  RowMatrixX3<T> vertices;  // 778 x 3
  RowMatrixX3<T> joints16;  // 16 x 3, kinematic joints in MANO order
  RowMatrixX3<T> joints21;  // 21 x 3, MediaPipe order (kManoToMediaPipe)
};
using ManoOutput = ManoOutputT<double>;

// pose51 = [global axis-angle (3), PCA coefficients (45), translation (3)], as HO-Cap's
// poses_m rows. The templated form (for ceres::Jet) is in hands/mano_forward.h.
ManoOutput forward(const ManoModel& model, const Eigen::Matrix<double, 51, 1>& pose51,
                   const std::array<double, 10>& betas);

}  // namespace hocap::hands
