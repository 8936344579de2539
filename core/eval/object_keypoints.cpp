#include "eval/object_keypoints.h"

#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "io/format_error.h"
#include "io/yaml_fields.h"
#include "objects/object_registry.h"

namespace hocap::eval {

std::vector<Eigen::Vector3d> farthestPointSample(const std::vector<Eigen::Vector3f>& vertices, int count) {
  std::vector<Eigen::Vector3d> out;
  if (vertices.empty() || count <= 0) return out;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& v : vertices) centroid += v.cast<double>();
  centroid /= static_cast<double>(vertices.size());
  std::vector<double> nearest(vertices.size(), std::numeric_limits<double>::max());
  std::size_t next = 0;
  double far = -1;
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (const double d = (vertices[i].cast<double>() - centroid).squaredNorm(); d > far) far = d, next = i;
  while (static_cast<int>(out.size()) < count) {
    out.push_back(vertices[next].cast<double>());
    double best = -1;
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      nearest[i] = std::min(nearest[i], (vertices[i].cast<double>() - out.back()).squaredNorm());
      if (nearest[i] > best) best = nearest[i], next = i;
    }
    if (best <= 0) break;  // fewer distinct vertices than asked for
  }
  return out;
}

std::vector<Eigen::Vector3d> objectKeypoints(const std::filesystem::path& meshFile, const io::TriangleMesh& mesh,
                                             const std::vector<int>& registeredVertices) {
  if (!registeredVertices.empty()) {
    std::vector<Eigen::Vector3d> out;
    for (const int v : registeredVertices) {
      if (v < 0 || static_cast<std::size_t>(v) >= mesh.vertices.size())
        throw io::FormatError(meshFile, "registered keypoint vertex " + std::to_string(v) + " is not one of its " +
                                            std::to_string(mesh.vertices.size()) + " vertices");
      out.push_back(mesh.vertices[static_cast<std::size_t>(v)].cast<double>());
    }
    return out;
  }
  const auto file = meshFile.parent_path() / "keypoints.json";
  if (!std::filesystem::exists(file)) return farthestPointSample(mesh.vertices, kDefaultObjectKeypoints);
  const nlohmann::json j = io::loadJsonFile(file);  // bounded: size, nesting, numbers
  if (!j.is_object() || !j.contains("keypoints") || !j["keypoints"].is_array() || j["keypoints"].empty())
    throw io::FormatError(file, "needs \"keypoints\": [[x, y, z], ...] (object frame, metres)");
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : j["keypoints"]) {
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      throw io::FormatError(file, "each keypoint must be [x, y, z] numbers");
    out.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  return out;
}

int nearestVertex(const io::TriangleMesh& mesh, const Eigen::Vector3d& point) {
  int best = -1;
  double bestD = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const double d = (mesh.vertices[i].cast<double>() - point).squaredNorm();
    if (d < bestD) bestD = d, best = static_cast<int>(i);
  }
  return best;
}

std::vector<std::vector<Eigen::Vector3d>> sequenceKeypoints(const io::Sequence& seq, const std::filesystem::path& registry) {
  std::vector<std::string> ids;
  for (const auto& obj : seq.objects) ids.push_back(obj.id);
  const auto records = objects::registeredRecords(ids, registry);
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (const auto& obj : seq.objects) {
    const auto it = records.find(obj.id);
    out.push_back(objectKeypoints(obj.cleaned_mesh, io::loadMesh(obj.cleaned_mesh), it == records.end() ? std::vector<int>{} : it->second.keypoint_vertices));
  }
  return out;
}

std::string keypointCountProblem(std::size_t count) {
  if (count >= static_cast<std::size_t>(kMinObjectKeypoints) && count <= static_cast<std::size_t>(kMaxObjectKeypoints)) return {};
  return std::to_string(count) + " keypoints: an object needs " + std::to_string(kMinObjectKeypoints) + " to " + std::to_string(kMaxObjectKeypoints);
}

}  // namespace hocap::eval
