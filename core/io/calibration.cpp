#include "io/calibration.h"

#include <yaml-cpp/yaml.h>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/yaml_fields.h"

namespace hocap::io {
namespace {

// Larger than any camera of the rig (RealSense colour 1920x1080, HoloLens PV 1920x1080): a
// bigger size is a corrupt file, and images and masks are allocated by it.
constexpr int kMaxImageSide = 16384;
// OpenCV's longest distortion model.
constexpr std::size_t kMaxCoeffs = 14;

void checkStream(const StreamIntrinsics& s, const std::string& stream, const std::filesystem::path& file) {
  if (s.width <= 0 || s.height <= 0 || s.width > kMaxImageSide || s.height > kMaxImageSide)
    throw FormatError(file, stream + ": image size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                                " must be positive and at most " + std::to_string(kMaxImageSide) + " a side");
  // Written as !(x > 0) so that a NaN, should one ever get here, is refused too.
  if (!(s.fx > 0) || !(s.fy > 0)) throw FormatError(file, stream + ": focal lengths must be positive");
  if (s.coeffs.size() > kMaxCoeffs)
    throw FormatError(file, stream + ".coeffs: " + std::to_string(s.coeffs.size()) + " distortion coefficients, at most " +
                                std::to_string(kMaxCoeffs) + " expected");
}

StreamIntrinsics readStreamYaml(const YAML::Node& root, const std::string& stream, const std::filesystem::path& file) {
  StreamIntrinsics s;
  s.width = yamlInt(root, stream + ".width", file);
  s.height = yamlInt(root, stream + ".height", file);
  s.fx = yamlDouble(root, stream + ".fx", file);
  s.fy = yamlDouble(root, stream + ".fy", file);
  s.ppx = yamlDouble(root, stream + ".ppx", file);
  s.ppy = yamlDouble(root, stream + ".ppy", file);
  if (root[stream]["coeffs"]) s.coeffs = yamlDoubles(root, stream + ".coeffs", file);
  checkStream(s, stream, file);
  return s;
}

StreamIntrinsics readStreamJson(const nlohmann::json& root, const std::string& stream, const std::filesystem::path& file) {
  StreamIntrinsics s;
  s.width = jsonInt(root, stream + ".width", file);
  s.height = jsonInt(root, stream + ".height", file);
  s.fx = jsonDouble(root, stream + ".fx", file);
  s.fy = jsonDouble(root, stream + ".fy", file);
  s.ppx = jsonDouble(root, stream + ".ppx", file);
  s.ppy = jsonDouble(root, stream + ".ppy", file);
  if (root.contains(stream) && root[stream].contains("coeffs")) s.coeffs = jsonDoubles(root, stream + ".coeffs", file);
  checkStream(s, stream, file);
  return s;
}

void emitStream(YAML::Emitter& out, const char* name, const StreamIntrinsics& s) {
  out << YAML::Key << name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << s.width;
  out << YAML::Key << "height" << YAML::Value << s.height;
  out << YAML::Key << "fx" << YAML::Value << s.fx;
  out << YAML::Key << "fy" << YAML::Value << s.fy;
  out << YAML::Key << "ppx" << YAML::Value << s.ppx;
  out << YAML::Key << "ppy" << YAML::Value << s.ppy;
  out << YAML::Key << "coeffs" << YAML::Value << YAML::Flow << s.coeffs;
  out << YAML::EndMap;
}

Rigid34 fromValues(const std::vector<double>& v) {
  Rigid34 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(r * 4 + c)];
  return m;
}

// depth2color is an extrinsic like the rig's: a rotation and a translation, or nothing.
void checkDepth2Color(const CameraIntrinsics& c, const std::filesystem::path& file) {
  if (c.depth2color.empty()) return;
  if (const auto why = rigidTransformProblem(fromValues(c.depth2color)))
    throw FormatError(file, "depth2color is not a rigid transform: " + *why);
}

// A bad camera entry is dropped and reported (the other cameras stay usable); a bad world
// frame (tag_1) or master makes the whole file unusable.
void checkExtrinsics(Extrinsics& e, const std::filesystem::path& file, Problems* problems) {
  std::vector<std::pair<std::string, Rigid34>> kept;
  for (auto& [key, m] : e.entries) {
    if (auto why = rigidTransformProblem(m)) {
      FormatError err(file, "extrinsics." + key + " is not a rigid transform: " + *why);
      if (!problems || key == "tag_1" || serialsMatch(key, e.rs_master)) throw err;
      problems->push_back({file.string(), err.detail()});
      continue;
    }
    kept.emplace_back(key, m);
  }
  e.entries = std::move(kept);
  if (!e.find("tag_1")) throw FormatError(file, "extrinsics: missing entry 'tag_1' (the world frame)");
  if (!e.find(e.rs_master)) throw FormatError(file, "extrinsics: rs_master '" + e.rs_master + "' has no entry");
}

// YAML 1.2 readers type an unquoted digit string as an integer: serials are always quoted.
YAML::Emitter& emitSerial(YAML::Emitter& out, const std::string& serial) {
  return out << YAML::SingleQuoted << serial;
}

// 17 significant digits round-trip every double exactly.
constexpr int kDoubleDigits = 17;

}  // namespace

Eigen::Matrix3d StreamIntrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, ppx, 0, fy, ppy, 0, 0, 1;
  return k;
}

const Rigid34* Extrinsics::find(const std::string& key) const {
  for (const auto& [k, m] : entries)
    if (k == key) return &m;
  for (const auto& [k, m] : entries)
    if (serialsMatch(k, key)) return &m;
  return nullptr;
}

std::optional<Eigen::Isometry3d> Extrinsics::worldFromCam(const std::string& serial) const {
  const Rigid34* masterFromCam = find(serial);
  const Rigid34* masterFromTag = find("tag_1");
  if (!masterFromCam || !masterFromTag) return std::nullopt;
  return toIsometry(*masterFromTag).inverse() * toIsometry(*masterFromCam);
}

std::optional<std::string> rigidTransformProblem(const Rigid34& m, double tolerance) {
  if (!m.allFinite()) return "it holds NaN or infinite values";
  const Eigen::Matrix3d r = m.leftCols<3>();
  const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > tolerance) return "its rotation part is not orthonormal (max |R^T R - I| = " + std::to_string(orth) + ")";
  const double det = r.determinant();
  if (det < 0) return "its rotation part is a reflection (det = " + std::to_string(det) + ")";
  return std::nullopt;
}

Eigen::Isometry3d toIsometry(const Rigid34& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = m.leftCols<3>();
  t.translation() = m.col(3);
  return t;
}

Rigid34 toRigid34(const Eigen::Isometry3d& m) {
  Rigid34 r;
  r.leftCols<3>() = m.linear();
  r.col(3) = m.translation();
  return r;
}

CameraIntrinsics readIntrinsicsYaml(const std::filesystem::path& path) {
  const YAML::Node root = loadYamlFile(path);
  return readYamlFields(path, [&] {
    CameraIntrinsics c;
    c.serial = root["serial"] ? yamlString(root, "serial", path) : path.stem().string();
    c.color = readStreamYaml(root, "color", path);
    if (root["depth"]) c.depth = readStreamYaml(root, "depth", path);
    if (root["depth2color"]) c.depth2color = yamlDoubles(root, "depth2color", path, 12);
    checkDepth2Color(c, path);
    return c;
  });
}

CameraIntrinsics readIntrinsicsJson(const std::filesystem::path& path) {
  const nlohmann::json root = loadJsonFile(path);
  return readJsonFields(path, [&] {
    CameraIntrinsics c;
    c.serial = root.contains("serial") ? jsonString(root, "serial", path) : path.stem().string();
    c.color = readStreamJson(root, "color", path);
    if (root.contains("depth")) c.depth = readStreamJson(root, "depth", path);
    if (root.contains("depth2color")) c.depth2color = jsonDoubles(root, "depth2color", path, 12);
    checkDepth2Color(c, path);
    return c;
  });
}

void writeIntrinsicsYaml(const std::filesystem::path& path, const CameraIntrinsics& intr) {
  YAML::Emitter out;
  out.SetDoublePrecision(kDoubleDigits);
  out << YAML::BeginMap << YAML::Key << "serial" << YAML::Value;
  emitSerial(out, intr.serial);
  emitStream(out, "color", intr.color);
  emitStream(out, "depth", intr.depth);
  out << YAML::Key << "depth2color" << YAML::Value << YAML::Flow << intr.depth2color;
  out << YAML::EndMap;
  writeFileAtomic(path, std::string(out.c_str()) + "\n");
}

Extrinsics readExtrinsicsYaml(const std::filesystem::path& path, Problems* problems) {
  const YAML::Node root = loadYamlFile(path);
  return readYamlFields(path, [&] {
    Extrinsics e;
    e.rs_master = yamlString(root, "rs_master", path);
    const YAML::Node map = yamlRequire(root, "extrinsics", path);
    if (!map.IsMap()) throw FormatError(path, "extrinsics: expected a mapping of serial to 12 numbers");
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      e.entries.emplace_back(key, fromValues(yamlDoubles(map, key, path, 12)));
    }
    checkExtrinsics(e, path, problems);
    return e;
  });
}

Extrinsics readExtrinsicsJson(const std::filesystem::path& path, Problems* problems) {
  const nlohmann::json root = loadJsonFile(path);
  return readJsonFields(path, [&] {
    Extrinsics e;
    e.rs_master = jsonString(root, "rs_master", path);
    const auto& map = jsonRequire(root, "extrinsics", path);
    if (!map.is_object()) throw FormatError(path, "extrinsics: expected an object of serial to 12 numbers");
    for (auto it = map.begin(); it != map.end(); ++it)
      e.entries.emplace_back(it.key(), fromValues(jsonDoubles(map, it.key(), path, 12)));
    checkExtrinsics(e, path, problems);
    return e;
  });
}

void writeExtrinsicsYaml(const std::filesystem::path& path, const Extrinsics& extr) {
  YAML::Emitter out;
  out.SetDoublePrecision(kDoubleDigits);
  out << YAML::BeginMap << YAML::Key << "rs_master" << YAML::Value;
  emitSerial(out, extr.rs_master);
  out << YAML::Key << "extrinsics" << YAML::Value << YAML::BeginMap;
  for (const auto& [key, m] : extr.entries) {
    out << YAML::Key;
    emitSerial(out, key);
    std::vector<double> v(m.data(), m.data() + 12);  // row-major storage: the file's order
    out << YAML::Value << YAML::Flow << v;
  }
  out << YAML::EndMap << YAML::EndMap;
  writeFileAtomic(path, std::string(out.c_str()) + "\n");
}

std::vector<double> readManoBetasYaml(const std::filesystem::path& path) {
  const YAML::Node root = loadYamlFile(path);
  return readYamlFields(path, [&] { return yamlDoubles(root, "betas", path, 10); });
}

std::vector<double> readManoBetasJson(const std::filesystem::path& path) {
  return jsonDoubles(loadJsonFile(path), "betas", path, 10);
}

void writeManoBetasYaml(const std::filesystem::path& path, const std::vector<double>& betas) {
  YAML::Emitter out;
  out.SetDoublePrecision(kDoubleDigits);
  out << YAML::BeginMap << YAML::Key << "betas" << YAML::Value << YAML::Flow << betas << YAML::EndMap;
  writeFileAtomic(path, std::string(out.c_str()) + "\n");
}

}  // namespace hocap::io
