#include "io/mesh_io.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "io/format_error.h"

namespace hocap::io {

TriangleMesh loadMesh(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw FormatError(path, "mesh file is missing");
  Assimp::Importer importer;
  // No JoinIdenticalVertices: it would renumber vertices that keypoints refer to.
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode || scene->mNumMeshes == 0)
    throw FormatError(path, std::string("mesh cannot be read: ") + importer.GetErrorString());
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

}  // namespace hocap::io
