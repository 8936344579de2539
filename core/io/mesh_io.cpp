#include "io/mesh_io.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cstdint>
#include <cctype>
#include <fstream>
#include <optional>
#include <set>
#include <iomanip>
#include <iterator>
#include <limits>
#include <locale>
#include <sstream>
#include <string_view>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/safe_path.h"

namespace hocap::io {

namespace fs = std::filesystem;
namespace {

// assimp opens the other files a model names (an OBJ's mtllib, a glTF's buffers, ...) through
// this: only inside the model's folder (links followed), only for reading. Without a folder (a
// mesh from memory) nothing but the model itself is opened.
// Offset of the first NUL byte of a text format, if any. assimp's OBJ and MTL parsers take a
// NUL for the end of their buffer in some places and not in others, and read past the end
// (found by fuzz_mesh: "mtllib s\n\0\0map_Kd" is a SEGV); a text file never holds one.
std::optional<std::size_t> firstNul(std::string_view text) {
  const auto at = text.find('\0');
  return at == std::string_view::npos ? std::nullopt : std::optional<std::size_t>(at);
}

std::optional<std::size_t> firstNul(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string chunk(1 << 20, '\0');
  std::size_t offset = 0;
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount()));
    if (const auto at = firstNul(std::string_view(chunk.data(), n))) return offset + *at;
    offset += n;
  }
  return std::nullopt;
}

// The format assimp's reader is chosen by: the extension (or the memory hint), lower case,
// without its dot. assimp picks the reader by extension first and sniffs the content only when
// no reader claims it, and its sniffing finds "ply" anywhere in the first 200 bytes: the
// checks below are keyed by this same format, so no file reaches a reader they did not check.
std::string meshFormat(std::string ext) {
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool isObj(const std::string& format) { return format == "obj"; }

// A file whose extension no assimp reader claims would be sniffed by content, each reader
// guessing in turn: such files are refused, naming the formats that are read.
void requireKnownFormat(const std::string& format, const fs::path& name) {
  if (!format.empty() && Assimp::Importer().IsExtensionSupported("." + format)) return;
  throw FormatError(name, "mesh format '" + (format.empty() ? std::string("(no extension)") : format.substr(0, 16)) +
                              "' is not read; use .obj, .ply, .stl, .off, .glb, .gltf, .fbx, .dae or .3ds");
}

void refuseBinaryObj(std::optional<std::size_t> nul, const fs::path& name) {
  if (nul) throw FormatError(name, "an OBJ file is text, but byte " + std::to_string(*nul) + " is NUL (binary data or a damaged file)");
}

// assimp's OBJ parser takes every line starting with 'm' for a material library it then
// misreads (found by fuzz_mesh: "mtllib ./" then "map_dt" is a SEGV). OBJ's only such
// statements are mtllib and mg; anything else there (map_Kd belongs in a .mtl) is refused.
void refuseStrayObjStatements(std::string_view text, const fs::path& name) {
  std::size_t line = 1;
  for (std::size_t at = 0; at < text.size();) {
    std::size_t end = text.find('\n', at);
    if (end == std::string_view::npos) end = text.size();
    std::string_view l = text.substr(at, end - at);
    while (!l.empty() && (l.front() == ' ' || l.front() == '\t')) l.remove_prefix(1);
    if (!l.empty() && l.front() == 'm') {
      auto word = [&](std::string_view w) { return l.rfind(w, 0) == 0 && (l.size() == w.size() || std::isspace(static_cast<unsigned char>(l[w.size()]))); };
      if (!word("mtllib") && !word("mg"))
        throw FormatError(name, "OBJ line " + std::to_string(line) + " starts with '" + std::string(l.substr(0, std::min<std::size_t>(l.size(), 16))) +
                                    "', no OBJ statement (map_* and the like belong in a .mtl file)");
    }
    at = end + 1;
    ++line;
  }
}

class FolderIOSystem : public Assimp::DefaultIOSystem {
 public:
  FolderIOSystem(fs::path model, fs::path folder) : model_(normal(std::move(model))), folder_(std::move(folder)) {}
  bool Exists(const char* file) const override { return allowed(file) && DefaultIOSystem::Exists(file); }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    const std::string m = mode ? mode : "rb";
    if (m.find_first_of("wa+") != std::string::npos || !allowed(file)) return nullptr;
    // A material library with a NUL byte would meet the same parser fault as an OBJ: it is
    // left out (the geometry is read without its materials), as a missing one is.
    if (normal(file) != model_ && fs::path(file).extension() == ".mtl" && firstNul(fs::path(file))) return nullptr;
    return DefaultIOSystem::Open(file, mode);
  }

 private:
  static fs::path normal(const fs::path& p) {
    std::error_code ec;
    return fs::absolute(p, ec).lexically_normal();
  }
  bool allowed(const char* file) const {
    if (!file) return false;
    const fs::path p = normal(file);
    if (!model_.empty() && p == model_) return true;
    return !folder_.empty() && isInside(folder_, p);
  }
  fs::path model_, folder_;
};

// A count in a text header that exceeds the bytes present is a lie that would make assimp
// allocate for it (a PLY "element vertex 4000000000" in a 100-byte file): every element needs
// at least one byte.
std::uint64_t headerNumber(std::string_view token) {
  std::uint64_t n = 0;
  for (const char c : token) {
    if (c < '0' || c > '9') return std::numeric_limits<std::uint64_t>::max();  // "-1", "1e9": no count
    if (n > (std::numeric_limits<std::uint64_t>::max() - 9) / 10) return std::numeric_limits<std::uint64_t>::max();
    n = n * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return n;
}

std::vector<std::string> headerTokens(std::string_view text, std::size_t maxTokens, bool stopAtEndHeader) {
  std::vector<std::string> out;
  std::istringstream in{std::string(text)};
  std::string line;
  while (out.size() < maxTokens && std::getline(in, line)) {
    if (stopAtEndHeader && line.rfind("end_header", 0) == 0) break;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string w;
    while (out.size() < maxTokens && words >> w) out.push_back(w);
    if (stopAtEndHeader) out.push_back("\n");
  }
  return out;
}

// The PLY header's grammar, line by line up to end_header: ply, format, comment/obj_info,
// "element <name> <count>", "property <type> <name>", "property list <type> <type> <name>".
// assimp's reader takes garbled headers too and then loops on some for minutes (found by
// fuzz_mesh: "element veexr t400000", a property line of control bytes), so a header outside
// the grammar never reaches it.
void checkPlyHeaderLines(std::string_view head, const fs::path& name) {
  static const std::set<std::string, std::less<>> types{"char",  "uchar", "short",  "ushort", "int",    "uint",   "float",   "double",
                                                        "int8",  "uint8", "int16",  "uint16", "int32",  "uint32", "float32", "float64"};
  std::istringstream in{std::string(head)};
  std::string line;
  int number = 0;
  auto refuse = [&](const std::string& why) {
    throw FormatError(name, "PLY header line " + std::to_string(number) + " " + why + " (not a PLY file, or a damaged one)");
  };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (number == 1) {
      if (w.size() != 1 || w[0] != "ply") refuse("is not 'ply'");
      continue;
    }
    if (w.empty()) refuse("is empty");
    const auto& k = w[0];
    if (k == "end_header") return;
    if (k == "comment" || k == "obj_info") continue;
    if (k == "format") {
      if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) refuse("is not a format line");
    } else if (k == "element") {
      if (w.size() != 3 || w[2].find_first_not_of("0123456789") != std::string::npos) refuse("is not 'element <name> <count>'");
    } else if (k == "property") {
      const bool list = w.size() == 5 && w[1] == "list" && types.count(w[2]) && types.count(w[3]);
      if (!list && !(w.size() == 3 && types.count(w[1]))) refuse("is not 'property <type> <name>' or 'property list <type> <type> <name>'");
    } else {
      refuse("starts with '" + k.substr(0, 32) + "', no PLY keyword");
    }
  }
}

void checkHeaderCounts(std::string_view head, std::size_t size, const std::string& format, const fs::path& name) {
  auto refuse = [&](const std::string& what, std::uint64_t n) {
    throw FormatError(name, "its header declares " + std::to_string(n) + " " + what + " but the file holds only " +
                                std::to_string(size) + " bytes");
  };
  if (format == "ply" || head.rfind("ply", 0) == 0) {
    // A .ply must begin with the magic line "ply": assimp's reader also takes "pLy" and then
    // allocates for a count that the checks below would not have seen (found by fuzz_mesh).
    if (head.rfind("ply\n", 0) != 0 && head.rfind("ply\r\n", 0) != 0)
      throw FormatError(name, "PLY file does not begin with the line 'ply' (not a PLY file, or a damaged one)");
    // Every count up to end_header, not only on well-spelt "element <name> <count>" lines:
    // assimp's reader also takes a garbled "e-ement vertex 4000000000" (found by fuzz_mesh:
    // 20 s copying garbage). Comments may hold any number.
    // A header without end_header or without any element is no PLY; assimp's reader loops on
    // some such files for minutes (found by fuzz_mesh), so they never reach it.
    if (head.find("\nend_header") == std::string_view::npos || head.find("\nelement ") == std::string_view::npos)
      throw FormatError(name, "PLY header has no element or no end_header line (truncated or not a PLY file)");
    checkPlyHeaderLines(head, name);
    const auto t = headerTokens(head, 4096, true);
    bool comment = false;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] == "\n") { comment = false; continue; }
      if (i == 0 || t[i - 1] == "\n") comment = t[i] == "comment" || t[i] == "obj_info";
      if (comment || t[i].empty() || t[i].find_first_not_of("0123456789") != std::string::npos) continue;
      if (headerNumber(t[i]) > size) refuse(i >= 2 && t[i - 2] == "element" ? t[i - 1] + " elements" : "elements", headerNumber(t[i]));
    }
    return;
  }
  // OFF and its variants (COFF, NOFF, ...): the keyword, then vertex, face and edge counts.
  if (const auto t = headerTokens(head, 4, false); !t.empty() && t[0].size() <= 8 && t[0].ends_with("OFF")) {
    for (std::size_t i = 1; i < std::min<std::size_t>(t.size(), 3); ++i)
      if (headerNumber(t[i]) > size) refuse(i == 1 ? "vertices" : "faces", headerNumber(t[i]));
  }
}

// OFF's optional keyword: [ST][C][N][4][n]OFF. assimp's reader also takes what follows "OFF"
// on the same word ("OFF3") and then reads the counts from the wrong place (found by fuzz_mesh:
// 48 GB asked for by a 36-byte file), so only the keyword itself is accepted.
bool isOffKeyword(std::string_view w) {
  if (w.starts_with("ST")) w.remove_prefix(2);
  for (const char c : {'C', 'N', '4', 'n'})
    if (!w.empty() && w[0] == c) w.remove_prefix(1);
  return w == "OFF";
}

// An OFF file's faces, checked before assimp: its OFF reader passes a face naming a vertex
// beyond the list on to the post-processing, which writes out of bounds (found by fuzz_mesh:
// "30 1000" as a face line is a SEGV). Line by line: the keyword (optional, as in the format),
// the counts, the vertex lines, then each face's corner count and indices.
void checkOffFaces(std::string_view text, const fs::path& name) {
  std::istringstream in{std::string(text)};
  std::string line;
  auto next = [&](std::vector<std::string>& words) {
    while (std::getline(in, line)) {
      if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
      std::istringstream w(line);
      words.clear();
      for (std::string x; w >> x;) words.push_back(x);
      if (!words.empty()) return true;
    }
    return false;
  };
  std::vector<std::string> w;
  std::size_t at = 0;
  auto take = [&](const char* what) {
    while (at >= w.size()) {
      if (!next(w)) throw FormatError(name, std::string("OFF header ends before its ") + what);
      at = 0;
    }
    return w[at++];
  };
  std::string token = take("vertex count");
  if (isOffKeyword(token)) {
    // "nOFF": the dimension comes before the counts.
    if (token.find("nOFF") != std::string::npos && headerNumber(take("dimension")) > 16)
      throw FormatError(name, "nOFF dimension is not a number from 0 to 16");
    token = take("vertex count");
  }
  const std::uint64_t vertices = headerNumber(token), faces = headerNumber(take("face count"));
  if (vertices == std::numeric_limits<std::uint64_t>::max() || faces == std::numeric_limits<std::uint64_t>::max())
    throw FormatError(name, "OFF file does not begin with an OFF keyword and then the vertex and face counts (a word such as '" +
                                token.substr(0, 16) + "' is neither)");
  for (std::uint64_t v = 0; v < vertices; ++v)
    if (!next(w)) throw FormatError(name, "OFF file ends after " + std::to_string(v) + " of its " + std::to_string(vertices) + " vertices");
  for (std::uint64_t f = 0; f < faces; ++f) {
    if (!next(w)) throw FormatError(name, "OFF file ends after " + std::to_string(f) + " of its " + std::to_string(faces) + " faces");
    const std::uint64_t corners = headerNumber(w[0]);
    if (corners < 3 || corners > 1024 || w.size() < corners + 1)
      throw FormatError(name, "OFF face " + std::to_string(f) + " is not a corner count (3 to 1024) and that many vertex indices");
    for (std::uint64_t c = 1; c <= corners; ++c)
      if (headerNumber(w[c]) >= vertices)
        throw FormatError(name, "OFF face " + std::to_string(f) + " names vertex " + w[c].substr(0, 24) + " of " + std::to_string(vertices));
  }
}

// A texture the material names, if it stays inside the model's folder; else a problem line.
// Without a folder (from memory) only a plain relative name is kept.
void setTexture(TriangleMesh& mesh, const std::string& name, const fs::path& file, const fs::path& folder) {
  if (name.empty() || name[0] == '*') return;  // "*0": a texture embedded in the file, not a path
  const fs::path rel(name);
  bool inside;
  if (!folder.empty()) {
    inside = isInside(folder, folder / rel);
  } else {
    inside = rel.is_relative() && !rel.has_root_name();
    for (const auto& part : rel) inside &= part != "..";
  }
  if (!inside) {
    mesh.problems.push_back(file.string() + ": texture '" + name + "' lies outside the model's folder: left out");
    return;
  }
  mesh.texture = (folder.empty() ? file.parent_path() : folder) / rel;
}

void addVertices(TriangleMesh& mesh, const aiMesh* am, bool normals, bool uvs, const fs::path& path) {
  if (!am->mVertices && am->mNumVertices > 0) throw FormatError(path, "a mesh has vertices without positions");
  if (static_cast<std::size_t>(am->mNumVertices) > kMaxMeshVertices - mesh.vertices.size())
    throw FormatError(path, "more than " + std::to_string(kMaxMeshVertices) + " vertices");
  for (unsigned v = 0; v < am->mNumVertices; ++v) {
    const Eigen::Vector3f p(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
    if (!p.allFinite()) throw FormatError(path, "vertex " + std::to_string(mesh.vertices.size()) + " is not a finite point");
    mesh.vertices.push_back(p);
    if (normals) mesh.normals.emplace_back(am->mNormals[v].x, am->mNormals[v].y, am->mNormals[v].z);
    if (uvs) mesh.uvs.emplace_back(am->mTextureCoords[0][v].x, am->mTextureCoords[0][v].y);
  }
}

void addFaces(TriangleMesh& mesh, const aiMesh* am, int base, const fs::path& path) {
  for (unsigned f = 0; f < am->mNumFaces; ++f) {
    const aiFace& face = am->mFaces[f];
    if (face.mNumIndices != 3) continue;
    if (!face.mIndices) throw FormatError(path, "face " + std::to_string(f) + " has no vertex indices");
    for (unsigned k = 0; k < 3; ++k)
      if (face.mIndices[k] >= am->mNumVertices)
        throw FormatError(path, "face " + std::to_string(f) + " names vertex " + std::to_string(face.mIndices[k]) + " of " +
                                    std::to_string(am->mNumVertices));
    if (mesh.faces.size() >= kMaxMeshFaces) throw FormatError(path, "more than " + std::to_string(kMaxMeshFaces) + " faces");
    mesh.faces.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                            base + static_cast<int>(face.mIndices[2]));
  }
}

TriangleMesh fromScene(const aiScene* scene, const fs::path& path, const fs::path& folder) {
  TriangleMesh mesh;
  if (!scene->mMeshes) throw FormatError(path, "mesh cannot be read: no meshes");
  bool allNormals = true, allUvs = true;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!am) throw FormatError(path, "mesh " + std::to_string(m) + " is empty");
    allNormals &= am->HasNormals();
    allUvs &= am->HasTextureCoords(0);
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    if (am->mNumFaces > 0 && !am->mFaces) throw FormatError(path, "mesh " + std::to_string(m) + " has faces without indices");
    const int base = static_cast<int>(mesh.vertices.size());  // below kMaxMeshVertices: fits
    addVertices(mesh, am, allNormals, allUvs, path);
    addFaces(mesh, am, base, path);
    if (!scene->HasMaterials()) continue;
    if (am->mMaterialIndex >= scene->mNumMaterials || !scene->mMaterials[am->mMaterialIndex])
      throw FormatError(path, "mesh " + std::to_string(m) + " names material " + std::to_string(am->mMaterialIndex) + " of " +
                                  std::to_string(scene->mNumMaterials));
    aiString tex;
    if (mesh.texture.empty() && scene->mMaterials[am->mMaterialIndex]->GetTexture(aiTextureType_DIFFUSE, 0, &tex) == AI_SUCCESS)
      setTexture(mesh, tex.C_Str(), path, folder);
  }
  if (mesh.faces.empty()) throw FormatError(path, "mesh holds no triangles");
  return mesh;
}

// No JoinIdenticalVertices: it would renumber vertices that keypoints refer to. Applied after
// the raw scene's indices are checked (importWith).
constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_SortByPType;

// Runs assimp and turns whatever it throws (it may, for allocation failures) into FormatError.
template <typename Read>
TriangleMesh importWith(Assimp::Importer& importer, const fs::path& name, const fs::path& folder, Read&& read) {
  try {
    const aiScene* scene = read();
    if (!scene || !scene->mRootNode || scene->mNumMeshes == 0 || !scene->mMeshes)
      throw FormatError(name, std::string("mesh cannot be read: ") + importer.GetErrorString());
    // The readers pass a face naming a vertex beyond its mesh on to the post-processing, which
    // then writes out of bounds or aborts (found by fuzz_mesh in PLY and OFF files): every index
    // is checked on the raw scene, and only then are faces triangulated and sorted.
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* am = scene->mMeshes[m];
      if (!am || (am->mNumFaces > 0 && !am->mFaces)) throw FormatError(name, "mesh " + std::to_string(m) + " has faces without indices");
      for (unsigned f = 0; f < am->mNumFaces; ++f) {
        const aiFace& face = am->mFaces[f];
        // A face without corners (a reader's leftover of a face it could not read) breaks the
        // triangulation's count of what it makes (assimp aborts).
        if (face.mNumIndices == 0 || !face.mIndices) throw FormatError(name, "face " + std::to_string(f) + " has no vertex indices");
        for (unsigned k = 0; k < face.mNumIndices; ++k)
          if (face.mIndices[k] >= am->mNumVertices)
            throw FormatError(name, "face " + std::to_string(f) + " names vertex " + std::to_string(face.mIndices[k]) + " of " +
                                        std::to_string(am->mNumVertices));
      }
    }
    scene = importer.ApplyPostProcessing(kImportFlags);
    if (!scene) throw FormatError(name, std::string("mesh cannot be read: ") + importer.GetErrorString());
    return fromScene(scene, name, folder);
  } catch (const FormatError&) {
    throw;
  } catch (const std::exception& e) {
    throw FormatError(name, std::string("mesh cannot be read: ") + e.what());
  }
}

std::string headOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return head;
}

}  // namespace

TriangleMesh loadMesh(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FormatError(path, "mesh file is missing");
  const auto size = fs::file_size(path, ec);
  if (ec) throw FormatError(path, "mesh file cannot be read: " + ec.message());
  if (size > kMaxMeshBytes) throw FormatError(path, "mesh file of " + std::to_string(size) + " bytes is larger than the 1 GiB accepted");
  const std::string format = meshFormat(path.extension().string());
  requireKnownFormat(format, path);
  checkHeaderCounts(headOf(path), static_cast<std::size_t>(size), format, path);
  if (isObj(format)) {
    refuseBinaryObj(firstNul(path), path);
    std::ifstream in(path, std::ios::binary);
    refuseStrayObjStatements(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), path);
  }
  if (format == "off") {
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    checkOffFaces(text, path);
  }
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  Assimp::Importer importer;
  importer.SetIOHandler(new FolderIOSystem(path, folder));  // the importer owns it
  return importWith(importer, path, folder, [&] { return importer.ReadFile(path.string(), 0); });
}

TriangleMesh loadMeshFromMemory(const std::vector<std::byte>& bytes, const std::string& formatHint, const std::string& name) {
  if (bytes.empty()) throw FormatError(name, "mesh file is empty");
  if (bytes.size() > kMaxMeshBytes) throw FormatError(name, "mesh of " + std::to_string(bytes.size()) + " bytes is larger than the 1 GiB accepted");
  const std::string format = meshFormat(formatHint);
  requireKnownFormat(format, name);
  checkHeaderCounts(std::string_view(reinterpret_cast<const char*>(bytes.data()), std::min<std::size_t>(bytes.size(), 64 * 1024)),
                    bytes.size(), format, name);
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (isObj(format)) {
    refuseBinaryObj(firstNul(text), name);
    refuseStrayObjStatements(text, name);
  }
  if (format == "off") checkOffFaces(text, name);
  Assimp::Importer importer;
  importer.SetIOHandler(new FolderIOSystem({}, {}));  // nothing but the bytes
  return importWith(importer, name, {}, [&] { return importer.ReadFileFromMemory(bytes.data(), bytes.size(), 0, format.c_str()); });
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
