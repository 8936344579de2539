#include "io/yaml_fields.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <fstream>
#include <utility>

#include <yaml-cpp/depthguard.h>

#include "io/format_error.h"

namespace hocap::io {
namespace {

std::string lineOf(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

// Walks a dotted path; returns an undefined node when a part is absent.
YAML::Node walk(const YAML::Node& root, const std::string& key) {
  // reset() rebinds the handle; plain assignment would overwrite the referenced node.
  YAML::Node node;
  node.reset(root);
  std::size_t start = 0;
  while (start <= key.size()) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node child = std::as_const(node)[part];  // const: never inserts the key
    if (!child) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(child);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return node;
}

double scalarToDouble(const YAML::Node& n, const std::string& key, const std::filesystem::path& file) {
  if (!n.IsScalar()) throw FormatError(file, key + ": expected a number" + lineOf(n));
  const std::string text = n.Scalar();
  // yaml-cpp accepts "1e3" and ".nan"; std::from_chars gives exact, locale-free parsing.
  double v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e) {
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw FormatError(file, key + ": expected a number, got '" + text + "'" + lineOf(n));
    }
  }
  // A .nan or .inf focal length or extrinsic would pass every later check and poison a fit.
  if (!std::isfinite(v)) throw FormatError(file, key + ": expected a finite number, got '" + text + "'" + lineOf(n));
  return v;
}

const nlohmann::json* jsonWalk(const nlohmann::json& root, const std::string& key) {
  const nlohmann::json* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
    if (dot == std::string::npos) return node;
    start = dot + 1;
  }
}

double jsonToDouble(const nlohmann::json& n, const std::string& key, const std::filesystem::path& file) {
  if (!n.is_number()) throw FormatError(file, key + ": expected a number, got " + n.dump());
  const double v = n.get<double>();
  if (!std::isfinite(v)) throw FormatError(file, key + ": expected a finite number, got " + n.dump());
  return v;
}

}  // namespace

YAML::Node loadYamlFile(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw FormatError(path, "file is missing");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxYamlBytes)
    throw FormatError(path, "YAML file of " + std::to_string(size) + " bytes is larger than the " +
                                std::to_string(kMaxYamlBytes >> 20) + " MiB accepted");
  try {
    YAML::Node root = YAML::LoadFile(path.string());
    if (!root.IsMap()) throw FormatError(path, "expected a YAML mapping at the top level");
    return root;
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's parser recurses, but stops itself at its depth guard (about 500 nested
    // brackets); its own message says only "bad file".
    throw FormatError(path, "YAML nests too deep (line " + std::to_string(e.mark.line + 1) + ")");
  } catch (const YAML::ParserException& e) {
    throw FormatError(path, "YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::BadFile&) {
    throw FormatError(path, "cannot be opened");
  } catch (const YAML::Exception& e) {
    throw FormatError(path, "unreadable YAML: " + e.msg);
  }
}

void throwYamlFieldError(const std::filesystem::path& file, const YAML::Exception& e) {
  const std::string line = e.mark.line >= 0 ? " (line " + std::to_string(e.mark.line + 1) + ")" : "";
  throw FormatError(file, e.msg + line);
}

namespace {

// The deepest bracket nesting outside strings, stopping early once past `limit`.
int jsonNesting(std::string_view text, int limit) {
  int depth = 0, deepest = 0;
  bool inString = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\') ++i;
      else if (c == '"') inString = false;
      continue;
    }
    if (c == '"') inString = true;
    else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

}  // namespace

nlohmann::json parseJsonText(std::string_view text, const std::filesystem::path& source) {
  if (text.size() > kMaxJsonBytes)
    throw FormatError(source, "JSON document of " + std::to_string(text.size()) + " bytes is larger than the " +
                                  std::to_string(kMaxJsonBytes >> 20) + " MiB accepted");
  if (jsonNesting(text, kMaxJsonDepth) > kMaxJsonDepth)
    throw FormatError(source, "JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(source, std::string("JSON syntax error: ") + e.what());
  }
}

nlohmann::json loadJsonFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, std::filesystem::exists(path) ? "cannot be opened" : "file is missing");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxJsonBytes)
    throw FormatError(path, "JSON file of " + std::to_string(size) + " bytes is larger than the " +
                                std::to_string(kMaxJsonBytes >> 20) + " MiB accepted");
  std::string text;
  if (!ec) text.reserve(static_cast<std::size_t>(size));
  text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) throw FormatError(path, "read failed");
  return parseJsonText(text, path);
}

void throwJsonFieldError(const std::filesystem::path& file, const std::exception& e) {
  // nlohmann's texts read "[json.exception.type_error.302] type must be number, but is string".
  std::string what = e.what();
  if (const auto close = what.find("] "); what.starts_with("[json.exception.") && close != std::string::npos)
    what = what.substr(close + 2);
  throw FormatError(file, what);
}

YAML::Node yamlRequire(const YAML::Node& root, const std::string& key, const std::filesystem::path& file) {
  YAML::Node n = walk(root, key);
  if (!n.IsDefined() || n.IsNull()) throw FormatError(file, "missing key '" + key + "'");
  return n;
}

double yamlDouble(const YAML::Node& root, const std::string& key, const std::filesystem::path& file) {
  return scalarToDouble(yamlRequire(root, key, file), key, file);
}

int yamlInt(const YAML::Node& root, const std::string& key, const std::filesystem::path& file) {
  const YAML::Node n = yamlRequire(root, key, file);
  try {
    if (n.IsScalar()) return n.as<int>();
  } catch (const YAML::Exception&) {
  }
  throw FormatError(file, key + ": expected an integer, got '" + (n.IsScalar() ? n.Scalar() : std::string("a non-scalar")) +
                              "'" + lineOf(n));
}

std::string yamlString(const YAML::Node& root, const std::string& key, const std::filesystem::path& file) {
  const YAML::Node n = yamlRequire(root, key, file);
  if (!n.IsScalar()) throw FormatError(file, key + ": expected a text value" + lineOf(n));
  return n.Scalar();
}

std::vector<double> yamlDoubles(const YAML::Node& root, const std::string& key, const std::filesystem::path& file,
                                std::size_t expectedCount) {
  const YAML::Node n = yamlRequire(root, key, file);
  if (!n.IsSequence()) throw FormatError(file, key + ": expected a list of numbers" + lineOf(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(scalarToDouble(n[i], key + "[" + std::to_string(i) + "]", file));
  if (expectedCount && out.size() != expectedCount)
    throw FormatError(file, key + ": expected " + std::to_string(expectedCount) + " numbers, found " +
                                std::to_string(out.size()) + lineOf(n));
  return out;
}

std::vector<std::string> yamlStrings(const YAML::Node& root, const std::string& key, const std::filesystem::path& file) {
  const YAML::Node n = yamlRequire(root, key, file);
  if (!n.IsSequence()) throw FormatError(file, key + ": expected a list" + lineOf(n));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) throw FormatError(file, key + "[" + std::to_string(i) + "]: expected a text value" + lineOf(n[i]));
    out.push_back(n[i].Scalar());
  }
  return out;
}

const nlohmann::json& jsonRequire(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file) {
  const auto* n = jsonWalk(root, key);
  if (!n || n->is_null()) throw FormatError(file, "missing key '" + key + "'");
  return *n;
}

double jsonDouble(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file) {
  return jsonToDouble(jsonRequire(root, key, file), key, file);
}

int jsonInt(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file) {
  return jsonIntValue(jsonRequire(root, key, file), key, file);
}

int jsonIntValue(const nlohmann::json& n, const std::string& where, const std::filesystem::path& file) {
  // get<int>() would wrap 4294967295 to -1 and so pass a ">= 0" check.
  if (!n.is_number_integer() || (n.is_number_unsigned() && n.get<std::uint64_t>() > std::numeric_limits<int>::max()) ||
      (!n.is_number_unsigned() && (n.get<std::int64_t>() > std::numeric_limits<int>::max() ||
                                   n.get<std::int64_t>() < std::numeric_limits<int>::min())))
    throw FormatError(file, where + ": expected an integer from -2147483648 to 2147483647, got " + n.dump().substr(0, 40));
  return n.get<int>();
}

std::string jsonString(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file) {
  const auto& n = jsonRequire(root, key, file);
  if (n.is_string()) return n.get<std::string>();
  if (n.is_number_integer()) return std::to_string(n.get<long long>());
  throw FormatError(file, key + ": expected a text value, got " + n.dump());
}

std::vector<double> jsonDoubles(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file,
                                std::size_t expectedCount) {
  const auto& n = jsonRequire(root, key, file);
  if (!n.is_array()) throw FormatError(file, key + ": expected a list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(jsonToDouble(n[i], key + "[" + std::to_string(i) + "]", file));
  if (expectedCount && out.size() != expectedCount)
    throw FormatError(file, key + ": expected " + std::to_string(expectedCount) + " numbers, found " + std::to_string(out.size()));
  return out;
}

std::vector<std::string> jsonStrings(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file) {
  const auto& n = jsonRequire(root, key, file);
  if (!n.is_array()) throw FormatError(file, key + ": expected a list");
  std::vector<std::string> out;
  for (const auto& v : n) {
    if (v.is_string()) out.push_back(v.get<std::string>());
    else if (v.is_number_integer()) out.push_back(std::to_string(v.get<long long>()));
    else throw FormatError(file, key + ": expected text values, got " + v.dump());
  }
  return out;
}

bool serialsMatch(const std::string& a, const std::string& b) {
  if (a == b) return true;
  auto digits = [](const std::string& s) { return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }); };
  if (!digits(a) || !digits(b)) return false;
  auto strip = [](const std::string& s) {
    const auto p = s.find_first_not_of('0');
    return p == std::string::npos ? std::string("0") : s.substr(p);
  };
  return strip(a) == strip(b);
}

}  // namespace hocap::io
