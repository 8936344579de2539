#pragma once
// The annotation files of a HO-Cap sequence with their exact dtypes and shapes:
// poses_o.npy (num_objects,N,7) float32, poses_m.npy (2,N,51) float32, poses_pv.npy (N,7) or
// (N,4,4), and label_XXXXXX.npz per RealSense view and frame. Poses in files are
// [qx,qy,qz,qw, tx,ty,tz]: xyzw quaternion, then translation in metres.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "io/npy.h"

namespace hocap::io {

inline constexpr int kNumHandJoints = 21;
inline constexpr int kManoPoseDim = 51;  // [0:3] global axis-angle, [3:48] PCA, [48:51] translation

// Compares a header with what a file must hold; -1 in `shape` matches any length.
// Returns the problem in words ("dtype is float64, expected float32"), or nothing.
std::optional<std::string> arrayProblem(DType dtype, std::size_t itemsize, const std::vector<std::size_t>& shape,
                                        const std::vector<DType>& allowed, const std::vector<long>& expected);
std::string shapeText(const std::vector<long>& shape);

Eigen::Isometry3d poseFromXyzwT(const float* v);
// HO-Cap fills a pose that does not exist with -1; no unit quaternion has x = w = -1.
inline bool isUnsetPose(const float* v) { return v[0] == -1.f && v[3] == -1.f; }
// Any targetFromSource (world_from_object in poses files, cam_from_object in labels).
void poseToXyzwT(const Eigen::Isometry3d& targetFromSource, float* out);

// Each validates dtype and shape (numFrames/numObjects -1: any) and throws FormatError.
NpyArray readPosesO(const std::filesystem::path& path, long numObjects = -1, long numFrames = -1);
NpyArray readPosesM(const std::filesystem::path& path, long numFrames = -1);
std::vector<Eigen::Isometry3d> readPosesPv(const std::filesystem::path& path, long numFrames = -1);
void writePosesO(const std::filesystem::path& path, const NpyArray& poses);
void writePosesM(const std::filesystem::path& path, const NpyArray& poses);
void writePosesPv(const std::filesystem::path& path, const std::vector<Eigen::Isometry3d>& poses);  // (N,7)

using RowMatrix3f = Eigen::Matrix<float, 3, 3, Eigen::RowMajor>;
using RowMatrix4f = Eigen::Matrix<float, 4, 4, Eigen::RowMajor>;

// One label_XXXXXX.npz: everything annotated in one RealSense image. Hand rows: 0 right, 1 left.
struct LabelFrame {
  RowMatrix3f cam_K = RowMatrix3f::Identity();
  std::vector<RowMatrix4f> obj_poses;                          // object to camera
  std::array<std::array<Eigen::Vector3f, kNumHandJoints>, 2> hand_joints_3d;  // camera m, -1 = missing
  std::array<std::array<Eigen::Matrix<std::int64_t, 2, 1>, kNumHandJoints>, 2> hand_joints_2d;  // px, -1 = missing
  cv::Mat seg_mask;                                            // CV_8UC1; 0 bg, 1..4 objects, 5 right, 6 left
  std::vector<std::int64_t> obj_class_inds;
  std::vector<std::string> obj_class_names;

  LabelFrame();  // hands missing, no objects
};

// The largest seg_mask side read when the camera's size is not given: above any RealSense or
// HoloLens image.
inline constexpr std::size_t kMaxMaskSide = 8192;

// Validates every key, dtype and shape; `height`/`width` -1 accept any mask size up to
// kMaxMaskSide a side (pass the camera's size wherever it is known).
LabelFrame readLabelFrame(const std::filesystem::path& path, int height = -1, int width = -1);
void writeLabelFrame(const std::filesystem::path& path, const LabelFrame& label);
// The bytes writeLabelFrame would write (np.savez_compressed's layout), for stages that commit
// their outputs together; `path` only names the file in errors.
std::vector<std::byte> serializeLabelFrame(const LabelFrame& label, const std::filesystem::path& path);

}  // namespace hocap::io
