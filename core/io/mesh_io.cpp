#include "io/mesh_io.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <iomanip>
#include <locale>
#include <sstream>

#include "io/atomic_write.h"
#include "io/format_error.h"

namespace hocap::io {

namespace {

TriangleMesh fromScene(const aiScene* scene, const std::filesystem::path& path) {
  TriangleMesh mesh;
  bool allNormals = true, allUvs = true;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    allNormals &= am->HasNormals();
    allUvs &= am->HasTextureCoords(0);
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      mesh.vertices.emplace_back(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
      if (allNormals) mesh.normals.emplace_back(am->mNormals[v].x, am->mNormals[v].y, am->mNormals[v].z);
      if (allUvs) mesh.uvs.emplace_back(am->mTextureCoords[0][v].x, am->mTextureCoords[0][v].y);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.faces.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                              base + static_cast<int>(face.mIndices[2]));
    }
    if (mesh.texture.empty() && scene->HasMaterials()) {
      aiString tex;
      if (scene->mMaterials[am->mMaterialIndex]->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS)
        mesh.texture = path.parent_path() / tex.C_Str();
    }
  }
  if (mesh.faces.empty()) throw FormatError(path, "mesh holds no triangles");
  return mesh;
}

// No JoinIdenticalVertices: it would renumber vertices that keypoints refer to.
constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_SortByPType;

}  // namespace

TriangleMesh loadMesh(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw FormatError(path, "mesh file is missing");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), kImportFlags);
  if (!scene || !scene->mRootNode || scene->mNumMeshes == 0)
    throw FormatError(path, std::string("mesh cannot be read: ") + importer.GetErrorString());
  return fromScene(scene, path);
}

TriangleMesh loadMeshFromMemory(const std::vector<std::byte>& bytes, const std::string& formatHint, const std::string& name) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), kImportFlags, formatHint.c_str());
  if (!scene || !scene->mRootNode || scene->mNumMeshes == 0)
    throw FormatError(name, std::string("mesh cannot be read: ") + importer.GetErrorString());
  return fromScene(scene, name);
}

void writeObj(const std::filesystem::path& path, const TriangleMesh& mesh, const std::string& textureFile) {
  std::ostringstream obj;
  obj.imbue(std::locale::classic());
  obj << std::setprecision(9);
  const bool uv = mesh.uvs.size() == mesh.vertices.size() && !mesh.uvs.empty();
  const bool normals = mesh.normals.size() == mesh.vertices.size() && !mesh.normals.empty();
  const auto stem = path.stem().string();
  if (!textureFile.empty()) obj << "mtllib " << stem << ".mtl\nusemtl material_0\n";
  for (const auto& v : mesh.vertices) obj << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  if (uv)
    for (const auto& t : mesh.uvs) obj << "vt " << t.x() << ' ' << t.y() << '\n';
  if (normals)
    for (const auto& n : mesh.normals) obj << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
  for (const auto& f : mesh.faces) {
    obj << 'f';
    for (int k = 0; k < 3; ++k) {
      const int i = f[k] + 1;
      obj << ' ' << i;
      if (uv || normals) obj << '/' << (uv ? std::to_string(i) : std::string());
      if (normals) obj << '/' << i;
    }
    obj << '\n';
  }
  writeFileAtomic(path, obj.str());
  if (!textureFile.empty()) {
    std::ostringstream mtl;
    mtl << "newmtl material_0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\nmap_Kd " << textureFile << '\n';
    writeFileAtomic(path.parent_path() / (stem + ".mtl"), mtl.str());
  }
}

}  // namespace hocap::io
