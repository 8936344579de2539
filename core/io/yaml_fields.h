#pragma once
// Typed reads of YAML and JSON fields that fail with the file, the key path and the line,
// e.g. "calibration/intrinsics/x.yaml: color.fx: expected a number, got 'abc' (line 5)".
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace hocap::io {

// Parses a YAML file; a syntax error, nesting past yaml-cpp's depth guard or any other yaml-cpp
// error becomes a FormatError naming the file and line. A file over kMaxYamlBytes is refused
// unread (meta, intrinsics and extrinsics files are a few KiB).
inline constexpr std::size_t kMaxYamlBytes = std::size_t{64} << 20;
YAML::Node loadYamlFile(const std::filesystem::path& path);
// Runs `read` (code that walks a loaded document) and turns the yaml-cpp errors it throws
// (operator[] on a scalar, a failed as<T>()) into a FormatError naming `file`.
template <typename Read>
auto readYamlFields(const std::filesystem::path& file, Read&& read) -> decltype(read());

// The one way a JSON document from a file is read. Refused before parsing: a file over
// kMaxJsonBytes, nesting deeper than kMaxJsonDepth (nlohmann's dump and copy recurse, so
// 100,000 brackets would overflow the stack). Every nlohmann error (syntax, a number out of
// range such as 1e400) becomes a FormatError naming `source`.
inline constexpr std::size_t kMaxJsonBytes = std::size_t{512} << 20;
inline constexpr int kMaxJsonDepth = 128;
nlohmann::json parseJsonText(std::string_view text, const std::filesystem::path& source);
nlohmann::json loadJsonFile(const std::filesystem::path& path);
// Runs `read` (code that walks a parsed document with at(), get<>() ...) and turns the
// nlohmann errors it throws (a missing key, a string where a number is expected) into a
// FormatError naming `file`.
template <typename Read>
auto readJsonFields(const std::filesystem::path& file, Read&& read) -> decltype(read());

// `key` may be a dotted path ("color.fx").
YAML::Node yamlRequire(const YAML::Node& root, const std::string& key, const std::filesystem::path& file);
double yamlDouble(const YAML::Node& root, const std::string& key, const std::filesystem::path& file);
int yamlInt(const YAML::Node& root, const std::string& key, const std::filesystem::path& file);
std::string yamlString(const YAML::Node& root, const std::string& key, const std::filesystem::path& file);
std::vector<double> yamlDoubles(const YAML::Node& root, const std::string& key, const std::filesystem::path& file,
                                std::size_t expectedCount = 0);
std::vector<std::string> yamlStrings(const YAML::Node& root, const std::string& key, const std::filesystem::path& file);

const nlohmann::json& jsonRequire(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file);
double jsonDouble(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file);
int jsonInt(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file);
// The same check for a value already in hand (an array's element); `where` names it
// ("swap_hands[2][0]") in the error.
int jsonIntValue(const nlohmann::json& value, const std::string& where, const std::filesystem::path& file);
std::string jsonString(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file);
std::vector<double> jsonDoubles(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file,
                                std::size_t expectedCount = 0);
std::vector<std::string> jsonStrings(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file);

// RealSense serials are digit strings with leading zeros; a YAML 1.2 reader turns an unquoted
// 043422252387 into the integer 43422252387. Two serials match if equal, or if both are all
// digits and equal as numbers.
bool serialsMatch(const std::string& a, const std::string& b);

[[noreturn]] void throwJsonFieldError(const std::filesystem::path& file, const std::exception& e);
[[noreturn]] void throwYamlFieldError(const std::filesystem::path& file, const YAML::Exception& e);

template <typename Read>
auto readYamlFields(const std::filesystem::path& file, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const YAML::Exception& e) {
    throwYamlFieldError(file, e);
  }
}

template <typename Read>
auto readJsonFields(const std::filesystem::path& file, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const nlohmann::json::exception& e) {
    throwJsonFieldError(file, e);
  }
}

}  // namespace hocap::io
