#pragma once
// Object meshes through assimp (OBJ, PLY, OFF, STL, ...), as one triangle mesh in metres.
// Vertex order is kept as stored in the file when the format allows it (OBJ and PLY meshes of
// HO-Cap are indexed by vertex id for keypoints and ADD).
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace hocap::io {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::vector<Eigen::Vector3f> normals;  // per vertex; empty if the file has none
  std::vector<Eigen::Vector2f> uvs;      // per vertex; empty if untextured
  std::filesystem::path texture;         // diffuse texture file, if any
};

// Throws FormatError naming the file when assimp cannot read it or it holds no triangles.
TriangleMesh loadMesh(const std::filesystem::path& path);
// From bytes in memory; `formatHint` is the file extension ("ply", "off", "obj").
TriangleMesh loadMeshFromMemory(const std::vector<std::byte>& bytes, const std::string& formatHint,
                                const std::string& nameForErrors);

// Wavefront OBJ with normals and UVs when present; with `texture` (a PNG next to it) also the
// .mtl that names it, as HO-Cap's textured_mesh.obj / .mtl / textured_mesh_0.png. Atomic writes.
void writeObj(const std::filesystem::path& path, const TriangleMesh& mesh, const std::string& textureFile = {});

}  // namespace hocap::io
