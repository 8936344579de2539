#pragma once
// Typed reads of YAML and JSON fields that fail with the file, the key path and the line,
// e.g. "calibration/intrinsics/x.yaml: color.fx: expected a number, got 'abc' (line 5)".
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hocap::io {

// Parses a YAML file; a syntax error becomes a FormatError naming the file and line.
YAML::Node loadYamlFile(const std::filesystem::path& path);
nlohmann::json loadJsonFile(const std::filesystem::path& path);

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
std::string jsonString(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file);
std::vector<double> jsonDoubles(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file,
                                std::size_t expectedCount = 0);
std::vector<std::string> jsonStrings(const nlohmann::json& root, const std::string& key, const std::filesystem::path& file);

// RealSense serials are digit strings with leading zeros; a YAML 1.2 reader turns an unquoted
// 043422252387 into the integer 43422252387. Two serials match if equal, or if both are all
// digits and equal as numbers.
bool serialsMatch(const std::string& a, const std::string& b);

}  // namespace hocap::io
