#include "io/sequence_meta.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/safe_path.h"
#include "io/yaml_fields.h"

namespace hocap::io {
namespace {

// Nine hours at 30 fps; HO-Cap's recordings are about a minute. Every per-frame array and
// every check over the frames is sized by this count, so a corrupt one must not pass.
constexpr int kMaxFrames = 1'000'000;
// Larger than any camera of the rig: images and masks are allocated by these sizes.
constexpr int kMaxImageSide = 16384;

void validateSize(int w, int h, bool mayBeZero, const std::string& what, const std::filesystem::path& file) {
  const int lo = mayBeZero ? 0 : 1;
  if (w < lo || h < lo || w > kMaxImageSide || h > kMaxImageSide)
    throw FormatError(file, what + ": image size " + std::to_string(w) + "x" + std::to_string(h) + " must be positive and at most " +
                                std::to_string(kMaxImageSide) + " a side");
}

// Serials, the subject, the extrinsics file and the object ids become parts of paths
// (calibration/intrinsics/<serial>.yaml, models/<id>/): a name with a separator or a ".." would
// point outside the dataset.
void validateNames(const SequenceMeta& m, const std::filesystem::path& file) {
  for (const auto& s : m.rs_serials) requirePathComponent(s, file, "realsense serial");
  if (!m.hl_serial.empty()) requirePathComponent(m.hl_serial, file, "hololens serial");
  if (!m.subject_id.empty()) requirePathComponent(m.subject_id, file, "subject id");
  requirePathComponent(m.extrinsics, file, "extrinsics");
  for (const auto& id : m.object_ids) requirePathComponent(id, file, "object id");
}

void validate(const SequenceMeta& m, const std::filesystem::path& file) {
  if (m.num_frames < 0) throw FormatError(file, "num_frames must not be negative");
  if (m.num_frames > kMaxFrames)
    throw FormatError(file, "num_frames " + std::to_string(m.num_frames) + " is more than the " + std::to_string(kMaxFrames) + " accepted");
  for (const auto& side : m.mano_sides)
    if (side != "right" && side != "left") throw FormatError(file, "mano_sides: '" + side + "' is neither 'right' nor 'left'");
  validateSize(m.rs_width, m.rs_height, false, "realsense", file);
  validateSize(m.pv_width, m.pv_height, true, "hololens", file);
  validateNames(m, file);
}

SequenceMeta metaFromYaml(const YAML::Node& root, const std::filesystem::path& path) {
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

SequenceMeta metaFromJson(const nlohmann::json& root, const std::filesystem::path& path) {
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

}  // namespace

SequenceMeta readMetaYaml(const std::filesystem::path& path) {
  const YAML::Node root = loadYamlFile(path);
  return readYamlFields(path, [&] { return metaFromYaml(root, path); });
}

SequenceMeta readMetaJson(const std::filesystem::path& path) {
  const nlohmann::json root = loadJsonFile(path);
  return readJsonFields(path, [&] { return metaFromJson(root, path); });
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

void rewriteObjectIds(const std::filesystem::path& path, const std::vector<std::string>& ids) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  // Lines without their ends; written back with the file's own (CRLF stays CRLF).
  const std::string eol = text.find("\r\n") != std::string::npos ? "\r\n" : "\n";
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    const auto end = text.find('\n', pos);
    lines.push_back(text.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
    if (!lines.back().empty() && lines.back().back() == '\r') lines.back().pop_back();
    pos = end == std::string::npos ? text.size() : end + 1;
  }
  // An id YAML would read as something else (0012, yes, null, 1e3) is quoted, as PyYAML needs.
  const auto scalar = [](const std::string& id) {
    static const std::regex plain("[A-Za-z_][A-Za-z0-9_.-]*");
    static const std::regex special("(?:y|Y|yes|Yes|YES|n|N|no|No|NO|true|True|TRUE|false|False|FALSE|on|On|ON|off|Off|OFF|null|Null|NULL)");
    if (std::regex_match(id, plain) && !std::regex_match(id, special)) return id;
    std::string q = "'";
    for (char c : id) q += c == '\'' ? std::string("''") : std::string(1, c);
    return q + "'";
  };
  std::size_t at = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind("object_ids:", 0) == 0) at = i;
  if (at == lines.size()) throw FormatError(path, "no top-level object_ids to change");
  std::string rest = lines[at].substr(std::string("object_ids:").size());
  rest.erase(0, rest.find_first_not_of(" \t"));
  std::vector<std::string> out(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(at));
  std::size_t next = at + 1;
  if (!rest.empty() && rest.front() == '[' && rest.find(']') != std::string::npos) {
    std::string flow = "object_ids: [";
    for (std::size_t i = 0; i < ids.size(); ++i) flow += (i ? ", " : "") + scalar(ids[i]);
    out.push_back(flow + "]" + rest.substr(rest.find(']') + 1));
  } else if (rest.empty() || rest.front() == '#') {
    // Block list: the items are the lines after it that start (after indentation) with "- ".
    std::string indent;
    while (next < lines.size()) {
      const auto first = lines[next].find_first_not_of(' ');
      if (first == std::string::npos || lines[next].compare(first, 2, "- ") != 0) break;
      indent = lines[next].substr(0, first);
      ++next;
    }
    out.push_back(lines[at]);
    // Items are written anew (a comment on an item line goes with it; the others stay).
    for (const auto& id : ids) out.push_back(indent + "- " + scalar(id));
  } else {
    throw FormatError(path, "object_ids is neither a [flow] nor a block list: change it by hand");
  }
  out.insert(out.end(), lines.begin() + static_cast<std::ptrdiff_t>(next), lines.end());
  std::string result;
  for (std::size_t i = 0; i < out.size(); ++i) result += out[i] + (i + 1 < out.size() || text.ends_with('\n') ? eol : "");
  // Read back before replacing: the new list and nothing else may have changed.
  const auto tmp = path.parent_path() / (path.filename().string() + ".check");
  writeFileAtomic(tmp, result);
  SequenceMeta before, after;
  try {
    before = readMetaYaml(path);
    after = readMetaYaml(tmp);
  } catch (...) {
    std::filesystem::remove(tmp);
    throw;
  }
  std::filesystem::remove(tmp);
  before.object_ids = ids;
  if (after.object_ids != ids || after.num_frames != before.num_frames || after.rs_serials != before.rs_serials ||
      after.mano_sides != before.mano_sides || after.extrinsics != before.extrinsics)
    throw FormatError(path, "object_ids could not be changed without touching the rest: change it by hand");
  writeFileAtomic(path, result);
}

}  // namespace hocap::io
