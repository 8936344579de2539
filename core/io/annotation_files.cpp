#include "io/annotation_files.h"

#include <cstring>

#include "geometry/se3.h"
#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/npz.h"

namespace hocap::io {
namespace {

std::string dtypeWord(DType t, std::size_t itemsize) {
  switch (t) {
    case DType::Bool: return "bool";
    case DType::Int8: return "int8";
    case DType::Int16: return "int16";
    case DType::Int32: return "int32";
    case DType::Int64: return "int64";
    case DType::UInt8: return "uint8";
    case DType::UInt16: return "uint16";
    case DType::UInt32: return "uint32";
    case DType::UInt64: return "uint64";
    case DType::Float16: return "float16";
    case DType::Float32: return "float32";
    case DType::Float64: return "float64";
    case DType::Unicode: return "str (" + dtypeName(t, itemsize) + ")";
  }
  return "?";
}

void require(const NpyArray& a, const std::string& what, const std::vector<DType>& allowed,
             const std::vector<long>& shape, const std::filesystem::path& file) {
  if (auto p = arrayProblem(a.dtype, a.itemsize, a.shape, allowed, shape)) throw FormatError(file, what + ": " + *p);
}

template <typename T>
std::vector<T> valuesOf(const NpzArchive& z, const std::string& key, const std::filesystem::path& file) {
  return z.at(key, file.string()).values<T>();
}

}  // namespace

std::string shapeText(const std::vector<long>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += shape[i] < 0 ? std::string("*") : std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

std::optional<std::string> arrayProblem(DType dtype, std::size_t itemsize, const std::vector<std::size_t>& shape,
                                        const std::vector<DType>& allowed, const std::vector<long>& expected) {
  bool okType = false;
  for (auto t : allowed) okType |= (t == dtype);
  if (!okType) {
    std::string want;
    for (std::size_t i = 0; i < allowed.size(); ++i) want += (i ? " or " : "") + dtypeWord(allowed[i], 4);
    return "dtype is " + dtypeWord(dtype, itemsize) + ", expected " + want;
  }
  bool okShape = shape.size() == expected.size();
  for (std::size_t i = 0; okShape && i < shape.size(); ++i)
    okShape = expected[i] < 0 || static_cast<long>(shape[i]) == expected[i];
  if (!okShape) {
    std::vector<long> got(shape.begin(), shape.end());
    return "shape is " + shapeText(got) + ", expected " + shapeText(expected);
  }
  return std::nullopt;
}

Eigen::Isometry3d poseFromXyzwT(const float* v) {
  std::array<double, 7> d;
  for (std::size_t i = 0; i < 7; ++i) d[i] = v[i];
  return geometry::fromXyzwT(d);
}

void poseToXyzwT(const Eigen::Isometry3d& pose, float* out) {
  std::array<double, 7> d;
  geometry::toXyzwT(pose, d);
  for (std::size_t i = 0; i < 7; ++i) out[i] = static_cast<float>(d[i]);
}

NpyArray readPosesO(const std::filesystem::path& path, long numObjects, long numFrames) {
  NpyArray a = readNpy(path);
  require(a, "poses_o", {DType::Float32}, {numObjects, numFrames, 7}, path);
  return a;
}

NpyArray readPosesM(const std::filesystem::path& path, long numFrames) {
  NpyArray a = readNpy(path);
  require(a, "poses_m", {DType::Float32}, {2, numFrames, kManoPoseDim}, path);
  return a;
}

std::vector<Eigen::Isometry3d> readPosesPv(const std::filesystem::path& path, long numFrames) {
  const NpyArray a = readNpy(path);
  const bool matrices = a.shape.size() == 3;
  require(a, "poses_pv", {DType::Float32, DType::Float64}, matrices ? std::vector<long>{numFrames, 4, 4} : std::vector<long>{numFrames, 7}, path);
  const auto v = a.asDoubles();
  std::vector<Eigen::Isometry3d> out(a.shape[0]);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (matrices) {
      Eigen::Matrix4d m;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m(r, c) = v[i * 16 + static_cast<std::size_t>(r * 4 + c)];
      out[i].matrix() = m;
    } else {
      float p[7];
      for (int k = 0; k < 7; ++k) p[k] = static_cast<float>(v[i * 7 + static_cast<std::size_t>(k)]);
      out[i] = poseFromXyzwT(p);
    }
  }
  return out;
}

void writePosesO(const std::filesystem::path& path, const NpyArray& poses) {
  require(poses, "poses_o", {DType::Float32}, {-1, -1, 7}, path);
  writeNpy(path, poses);
}

void writePosesM(const std::filesystem::path& path, const NpyArray& poses) {
  require(poses, "poses_m", {DType::Float32}, {2, -1, kManoPoseDim}, path);
  writeNpy(path, poses);
}

void writePosesPv(const std::filesystem::path& path, const std::vector<Eigen::Isometry3d>& poses) {
  std::vector<float> v(poses.size() * 7);
  for (std::size_t i = 0; i < poses.size(); ++i) poseToXyzwT(poses[i], v.data() + i * 7);
  writeNpy(path, NpyArray::from<float>({poses.size(), 7}, v));
}

LabelFrame::LabelFrame() {
  for (auto& hand : hand_joints_3d) hand.fill(Eigen::Vector3f::Constant(-1.f));
  for (auto& hand : hand_joints_2d) hand.fill(Eigen::Matrix<std::int64_t, 2, 1>::Constant(-1));
}

LabelFrame readLabelFrame(const std::filesystem::path& path, int height, int width) {
  const NpzArchive z = readNpz(path);
  const std::string src = path.string();
  for (const char* key : {"cam_K", "obj_poses", "hand_joints_3d", "hand_joints_2d", "seg_mask", "obj_class_inds", "obj_class_names"})
    z.at(key, src);  // names the first missing key
  const auto& inds = z.at("obj_class_inds", src);
  require(inds, "obj_class_inds", {DType::Int64}, {-1}, path);
  const long numObjects = static_cast<long>(inds.shape[0]);
  require(z.at("cam_K", src), "cam_K", {DType::Float32}, {3, 3}, path);
  require(z.at("obj_poses", src), "obj_poses", {DType::Float32}, {numObjects, 4, 4}, path);
  require(z.at("hand_joints_3d", src), "hand_joints_3d", {DType::Float32}, {2, kNumHandJoints, 3}, path);
  require(z.at("hand_joints_2d", src), "hand_joints_2d", {DType::Int64}, {2, kNumHandJoints, 2}, path);
  const auto& mask = z.at("seg_mask", src);
  require(mask, "seg_mask", {DType::UInt8}, {height, width}, path);
  // Without the camera's size (-1), a mask still becomes a cv::Mat of int sides: bounded, so a
  // shape such as (2^32 + 4, 1) is refused rather than cast to 4 rows.
  if (mask.shape[0] > kMaxMaskSide || mask.shape[1] > kMaxMaskSide)
    throw FormatError(path, "seg_mask: shape " + mask.shapeString() + " is larger than " + std::to_string(kMaxMaskSide) + " x " +
                                std::to_string(kMaxMaskSide));
  require(z.at("obj_class_names", src), "obj_class_names", {DType::Unicode}, {numObjects}, path);

  LabelFrame l;
  const auto k = valuesOf<float>(z, "cam_K", path);
  std::memcpy(l.cam_K.data(), k.data(), 9 * sizeof(float));
  const auto poses = valuesOf<float>(z, "obj_poses", path);
  l.obj_poses.resize(static_cast<std::size_t>(numObjects));
  for (std::size_t i = 0; i < l.obj_poses.size(); ++i) std::memcpy(l.obj_poses[i].data(), poses.data() + i * 16, 16 * sizeof(float));
  const auto j3 = valuesOf<float>(z, "hand_joints_3d", path);
  const auto j2 = valuesOf<std::int64_t>(z, "hand_joints_2d", path);
  for (std::size_t h = 0; h < 2; ++h)
    for (std::size_t j = 0; j < kNumHandJoints; ++j) {
      const std::size_t i = h * kNumHandJoints + j;
      l.hand_joints_3d[h][j] = Eigen::Vector3f(j3[i * 3], j3[i * 3 + 1], j3[i * 3 + 2]);
      l.hand_joints_2d[h][j] << j2[i * 2], j2[i * 2 + 1];
    }
  const std::size_t maskBytes = mask.shape[0] * mask.shape[1];  // both sides are bounded above
  if (mask.data.size() != maskBytes)
    throw FormatError(path, "seg_mask: holds " + std::to_string(mask.data.size()) + " bytes, shape " + mask.shapeString() +
                                " needs " + std::to_string(maskBytes));
  l.seg_mask = cv::Mat(static_cast<int>(mask.shape[0]), static_cast<int>(mask.shape[1]), CV_8UC1);
  if (maskBytes > 0) std::memcpy(l.seg_mask.data, mask.data.data(), maskBytes);
  l.obj_class_inds = inds.values<std::int64_t>();
  l.obj_class_names = z.at("obj_class_names", src).strings();
  return l;
}

void writeLabelFrame(const std::filesystem::path& path, const LabelFrame& label) { writeFileAtomic(path, serializeLabelFrame(label, path)); }

std::vector<std::byte> serializeLabelFrame(const LabelFrame& l, const std::filesystem::path& path) {
  const std::size_t n = l.obj_poses.size();
  if (l.obj_class_inds.size() != n || l.obj_class_names.size() != n)
    throw FormatError(path, "label: obj_poses, obj_class_inds and obj_class_names differ in length");
  if (l.seg_mask.type() != CV_8UC1) throw FormatError(path, "label: seg_mask must be CV_8UC1");
  NpzArchive z;
  z.set("cam_K", NpyArray::from<float>({3, 3}, std::span<const float>(l.cam_K.data(), 9)));
  std::vector<float> poses(n * 16);
  for (std::size_t i = 0; i < n; ++i) std::memcpy(poses.data() + i * 16, l.obj_poses[i].data(), 16 * sizeof(float));
  z.set("obj_poses", NpyArray::from<float>({n, 4, 4}, poses));
  std::vector<float> j3;
  std::vector<std::int64_t> j2;
  for (std::size_t h = 0; h < 2; ++h)
    for (std::size_t j = 0; j < kNumHandJoints; ++j) {
      for (int c = 0; c < 3; ++c) j3.push_back(l.hand_joints_3d[h][j][c]);
      for (int c = 0; c < 2; ++c) j2.push_back(l.hand_joints_2d[h][j][c]);
    }
  z.set("hand_joints_3d", NpyArray::from<float>({2, kNumHandJoints, 3}, j3));
  z.set("hand_joints_2d", NpyArray::from<std::int64_t>({2, kNumHandJoints, 2}, j2));
  const cv::Mat mask = l.seg_mask.isContinuous() ? l.seg_mask : l.seg_mask.clone();
  z.set("seg_mask", NpyArray::from<std::uint8_t>({static_cast<std::size_t>(mask.rows), static_cast<std::size_t>(mask.cols)},
                                                  std::span<const std::uint8_t>(mask.data, mask.total())));
  z.set("obj_class_inds", NpyArray::from<std::int64_t>({n}, l.obj_class_inds));
  z.set("obj_class_names", NpyArray::fromStrings({n}, l.obj_class_names));
  return serializeNpz(z, NpzCompression::Deflated);
}

}  // namespace hocap::io
