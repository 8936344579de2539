#pragma once
// The object keypoints the 2D error is measured on (the paper labels keypoints by hand): the
// ones defined for the object when there are some (<model folder>/keypoints.json, object frame
// metres), else 8 vertices of the cleaned mesh spread by farthest-point sampling.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "io/mesh_io.h"
#include "io/sequence.h"

namespace hocap::eval {

inline constexpr int kDefaultObjectKeypoints = 8;
// An object's own keypoints (the registry's, picked by hand): enough for a 2D error to mean
// something, few enough to label on 800 images.
inline constexpr int kMinObjectKeypoints = 4, kMaxObjectKeypoints = 8;
// Empty when `count` hand-picked keypoints may be stored, else why not (the window and
// `hocap objects set --keypoints` say the same).
std::string keypointCountProblem(std::size_t count);

// Deterministic: starts from the vertex farthest from the centroid.
std::vector<Eigen::Vector3d> farthestPointSample(const std::vector<Eigen::Vector3f>& vertices, int count);

// keypoints.json beside `meshFile` ({"keypoints": [[x, y, z], ...]}) if it exists, else the
// farthest-point sample of `mesh`. Throws io::FormatError naming the file if it is malformed.
// With `registeredVertices` (the object registry's keypoint vertex ids of the cleaned mesh,
// picked by a person) those vertices come first. Throws io::FormatError naming the mesh for a
// vertex id it does not have.
std::vector<Eigen::Vector3d> objectKeypoints(const std::filesystem::path& meshFile, const io::TriangleMesh& mesh,
                                             const std::vector<int>& registeredVertices = {});

// The vertex of `mesh` nearest to `point` (object frame), -1 for an empty mesh: a keypoint
// clicked on the surface is stored as the vertex a person sees there.
int nearestVertex(const io::TriangleMesh& mesh, const Eigen::Vector3d& point);

// objectKeypoints of every object of `seq`, with the picked vertices of the registry `registry`
// (empty: the user's default, read-only), as `hocap eval` and the label sets take them.
std::vector<std::vector<Eigen::Vector3d>> sequenceKeypoints(const io::Sequence& seq, const std::filesystem::path& registry = {});

}  // namespace hocap::eval
