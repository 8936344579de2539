#pragma once
// HO-Cap calibration files: per-camera intrinsics, the rig extrinsics and the subject's MANO
// shape, in the v2 YAML layout (read and written) and the v1 JSON layout (read).
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/problem.h"

namespace hocap::io {

struct StreamIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, ppx = 0, ppy = 0;
  std::vector<double> coeffs;  // distortion; HO-Cap's toolkit does not apply it
  Eigen::Matrix3d K() const;
};

struct CameraIntrinsics {
  std::string serial;
  StreamIntrinsics color;
  StreamIntrinsics depth;
  std::vector<double> depth2color;  // 12 values, row-major 3x4
};

// A row-major 3x4 [R|t] as stored, completed with [0,0,0,1].
using Rigid34 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;

struct Extrinsics {
  std::string rs_master;
  // In file order; keys are serials plus "tag_0" and "tag_1". A serial's matrix is
  // master_from_cam; tag_1's is master_from_tag1.
  std::vector<std::pair<std::string, Rigid34>> entries;

  const Rigid34* find(const std::string& key) const;  // serial-aware (see serialsMatch)
  // world = tag_1: world_from_cam = inv(master_from_tag1) * master_from_cam.
  std::optional<Eigen::Isometry3d> worldFromCam(const std::string& serial) const;
};

// Checks R is a rotation (orthonormal, det +1) within `tolerance`; returns why not, if not.
std::optional<std::string> rigidTransformProblem(const Rigid34& m, double tolerance = 1e-3);
Eigen::Isometry3d toIsometry(const Rigid34& m);
Rigid34 toRigid34(const Eigen::Isometry3d& targetFromSource);

CameraIntrinsics readIntrinsicsYaml(const std::filesystem::path& path);
CameraIntrinsics readIntrinsicsJson(const std::filesystem::path& path);  // v1
void writeIntrinsicsYaml(const std::filesystem::path& path, const CameraIntrinsics& intr);

// Throws FormatError on a syntax error, a missing tag_1 or master, or a wrong length. A camera
// entry that is not rigid throws too, unless `problems` is given: then it is reported there and
// left out, so the other cameras stay usable.
Extrinsics readExtrinsicsYaml(const std::filesystem::path& path, Problems* problems = nullptr);
Extrinsics readExtrinsicsJson(const std::filesystem::path& path, Problems* problems = nullptr);  // v1
void writeExtrinsicsYaml(const std::filesystem::path& path, const Extrinsics& extr);

// Subject shape: 10 MANO betas shared by both hands.
std::vector<double> readManoBetasYaml(const std::filesystem::path& path);
std::vector<double> readManoBetasJson(const std::filesystem::path& path);  // v1
void writeManoBetasYaml(const std::filesystem::path& path, const std::vector<double>& betas);

}  // namespace hocap::io
