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
  // What was left out of the file and why ("texture '../../x.png' lies outside the model's
  // folder"), each a line naming the file, for a Problems list.
  std::vector<std::string> problems;
};

// A mesh file is someone else's file: it is refused (FormatError naming it) when assimp cannot
// read it, it holds no triangles, a face names a vertex or a material it does not have, a
// vertex is not finite, it is larger than the bounds below, or a header's count exceeds the
// bytes present. Nothing outside the model's folder is read: assimp opens the files a model
// names (an OBJ's mtllib, a glTF's buffers) only inside it, and a texture that lies outside it
// is left out (a line in `problems`), never returned as `texture`.
inline constexpr std::size_t kMaxMeshBytes = std::size_t{1} << 30;
inline constexpr std::size_t kMaxMeshVertices = 20'000'000;
inline constexpr std::size_t kMaxMeshFaces = 40'000'000;
TriangleMesh loadMesh(const std::filesystem::path& path);
// From bytes in memory; `formatHint` is the file extension ("ply", "off", "obj"). The same
// checks; no other file is read at all (an OBJ's mtllib is ignored), and a texture is kept only
// as a plain relative name.
TriangleMesh loadMeshFromMemory(const std::vector<std::byte>& bytes, const std::string& formatHint,
                                const std::string& nameForErrors);

// Wavefront OBJ with normals and UVs when present; with `texture` (a PNG next to it) also the
// .mtl that names it, as HO-Cap's textured_mesh.obj / .mtl / textured_mesh_0.png. Atomic writes.
void writeObj(const std::filesystem::path& path, const TriangleMesh& mesh, const std::string& textureFile = {});

}  // namespace hocap::io
