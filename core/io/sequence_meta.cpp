#include "io/sequence_meta.h"

#include <yaml-cpp/yaml.h>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/yaml_fields.h"

namespace hocap::io {
namespace {

void validate(const SequenceMeta& m, const std::filesystem::path& file) {
  if (m.num_frames < 0) throw FormatError(file, "num_frames must not be negative");
  for (const auto& side : m.mano_sides)
    if (side != "right" && side != "left") throw FormatError(file, "mano_sides: '" + side + "' is neither 'right' nor 'left'");
  if (m.rs_width <= 0 || m.rs_height <= 0) throw FormatError(file, "realsense: image size must be positive");
}

}  // namespace

SequenceMeta readMetaYaml(const std::filesystem::path& path) {
  const YAML::Node root = loadYamlFile(path);
  SequenceMeta m;
  m.num_frames = yamlInt(root, "num_frames", path);
  m.object_ids = yamlStrings(root, "object_ids", path);
  m.mano_sides = yamlStrings(root, "mano_sides", path);
  if (root["task_id"]) m.task_id = yamlString(root, "task_id", path);
  if (root["subject_id"]) m.subject_id = yamlString(root, "subject_id", path);
  m.rs_serials = yamlStrings(root, "realsense.serials", path);
  m.rs_width = yamlInt(root, "realsense.width", path);
  m.rs_height = yamlInt(root, "realsense.height", path);
  if (root["hololens"]) {
    m.hl_serial = yamlString(root, "hololens.serial", path);
    m.pv_width = yamlInt(root, "hololens.pv_width", path);
    m.pv_height = yamlInt(root, "hololens.pv_height", path);
  }
  m.extrinsics = yamlString(root, "extrinsics", path);
  if (root["fps"]) m.fps = yamlDouble(root, "fps", path);
  validate(m, path);
  return m;
}

SequenceMeta readMetaJson(const std::filesystem::path& path) {
  const nlohmann::json root = loadJsonFile(path);
  SequenceMeta m;
  m.num_frames = jsonInt(root, "num_frames", path);
  m.object_ids = jsonStrings(root, "object_ids", path);
  m.mano_sides = jsonStrings(root, "mano_sides", path);
  if (root.contains("task_id")) m.task_id = jsonString(root, "task_id", path);
  m.rs_serials = jsonStrings(root, "realsense.serials", path);
  m.rs_width = jsonInt(root, "realsense.width", path);
  m.rs_height = jsonInt(root, "realsense.height", path);
  if (root.contains("hololens")) {
    const auto serials = jsonStrings(root, "hololens.serials", path);
    if (!serials.empty()) m.hl_serial = serials.front();
    m.pv_width = jsonInt(root, "hololens.pv_width", path);
    m.pv_height = jsonInt(root, "hololens.pv_height", path);
  }
  m.subject_id = jsonString(root, "calibration.mano", path);
  m.extrinsics = jsonString(root, "calibration.extrinsics", path);
  validate(m, path);
  return m;
}

void writeMetaYaml(const std::filesystem::path& path, const SequenceMeta& m) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "num_frames" << YAML::Value << m.num_frames;
  out << YAML::Key << "object_ids" << YAML::Value << YAML::Flow << m.object_ids;
  out << YAML::Key << "mano_sides" << YAML::Value << YAML::Flow << m.mano_sides;
  out << YAML::Key << "task_id" << YAML::Value << YAML::SingleQuoted << m.task_id;
  out << YAML::Key << "subject_id" << YAML::Value << m.subject_id;
  out << YAML::Key << "realsense" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "serials" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& s : m.rs_serials) out << YAML::SingleQuoted << s;  // keep leading zeros
  out << YAML::EndSeq;
  out << YAML::Key << "width" << YAML::Value << m.rs_width;
  out << YAML::Key << "height" << YAML::Value << m.rs_height << YAML::EndMap;
  if (!m.hl_serial.empty()) {
    out << YAML::Key << "hololens" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "serial" << YAML::Value << m.hl_serial;
    out << YAML::Key << "pv_width" << YAML::Value << m.pv_width;
    out << YAML::Key << "pv_height" << YAML::Value << m.pv_height << YAML::EndMap;
  }
  out << YAML::Key << "extrinsics" << YAML::Value << m.extrinsics;
  out << YAML::Key << "fps" << YAML::Value << m.fps;
  out << YAML::EndMap;
  writeFileAtomic(path, std::string(out.c_str()) + "\n");
}

}  // namespace hocap::io
