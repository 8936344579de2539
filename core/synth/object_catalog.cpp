#include "synth/object_catalog.h"

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "io/format_error.h"
#include "io/tar_gz.h"
#include "synth/mesh_tools.h"

namespace hocap::synth {
namespace {

const std::filesystem::path kOpencvData = "/usr/share/doc/opencv-doc/examples";
const std::filesystem::path kCgalData = "/usr/share/doc/libcgal-dev/data.tar.gz";

struct Kind {
  std::string name;
  std::filesystem::path file;  // empty: procedural
  std::string member;          // inside a .tar.gz
  Eigen::Vector3d upAxisRotation;  // axis-angle bringing the scan's up to +z
  double size;                     // largest extent, metres
  cv::Scalar colour;               // base colour of the texture (BGR)
};

const std::vector<Kind>& kinds() {
  static const std::vector<Kind> k{
      {"bunny", kOpencvData / "viz/data/bunny.ply", "", {M_PI / 2, 0, 0}, 0.13, {90, 140, 200}},
      {"box", "", "", {0, 0, 0}, 0.16, {60, 60, 200}},
      {"cylinder", "", "", {0, 0, 0}, 0.13, {200, 120, 40}},
      {"parasaurolophus", kOpencvData / "surface_matching/data/parasaurolophus_6700.ply", "", {0, 0, 0}, 0.16, {80, 180, 80}},
      {"armadillo", kCgalData, "data/meshes/armadillo.off", {M_PI / 2, 0, 0}, 0.14, {160, 160, 160}},
      {"dragon", kCgalData, "data/meshes/ChineseDragon-10kv.off", {M_PI / 2, 0, 0}, 0.15, {40, 170, 210}},
      // Only for `--hard-case thin`, not in availableObjectKinds(): the seed's shuffle of the
      // catalog, and so every recording made before it, stays as it was.
      {"plate", "", "", {0, 0, 0}, 0.15, {150, 90, 170}},
  };
  return k;
}

// A texture with structure at several scales: stripes, a checker and the base colour.
cv::Mat makeTexture(const cv::Scalar& base, int index) {
  cv::Mat tex(256, 256, CV_8UC3, base);
  for (int y = 0; y < 256; y += 32)
    for (int x = (y / 32 % 2) * 32; x < 256; x += 64) cv::rectangle(tex, {x, y, 32, 32}, base * 0.6, cv::FILLED);
  for (int i = 0; i < 256; i += 16) cv::line(tex, {i, 0}, {i, 255}, cv::Scalar(230, 230, 230) - base * 0.3, 1);
  cv::circle(tex, {128, 128}, 30 + 5 * index, cv::Scalar(255, 255, 255) - base, 6);
  return tex;
}

io::TriangleMesh loadKindMesh(const Kind& k) {
  if (k.name == "box") return makeBox({0.16, 0.10, 0.06});
  if (k.name == "cylinder") return makeCylinder(0.035, 0.13);
  if (k.name == "plate") return makeBox({0.15, 0.09, 0.008});
  if (!std::filesystem::exists(k.file)) throw io::FormatError(k.file, "real mesh for '" + k.name + "' is missing (install its Debian package)");
  if (k.member.empty()) return io::loadMesh(k.file);
  const auto bytes = io::readTarGzMember(k.file, k.member);
  return io::loadMeshFromMemory(bytes, std::filesystem::path(k.member).extension().string().substr(1), k.file.string() + ":" + k.member);
}

}  // namespace

std::vector<std::string> availableObjectKinds() {
  std::vector<std::string> out;
  for (const auto& k : kinds())
    if (k.name != "plate" && (k.file.empty() || std::filesystem::exists(k.file))) out.push_back(k.name);
  return out;
}

SynthObject makeSynthObject(const std::string& kindName, int index) {
  const Kind* kind = nullptr;
  for (const auto& k : kinds())
    if (k.name == kindName) kind = &k;
  if (!kind) throw std::invalid_argument("unknown synthetic object '" + kindName + "'");
  SynthObject o;
  o.id = "S01_" + std::to_string(index + 1);
  o.name = kind->name;
  io::TriangleMesh mesh = loadKindMesh(*kind);
  mesh = simplify(mesh, 10000);
  // Up axis to +z, centre the bounding box, then scale the largest extent to `size`.
  Eigen::Affine3d up = Eigen::Affine3d::Identity();
  if (kind->upAxisRotation.norm() > 0) up.linear() = Eigen::AngleAxisd(kind->upAxisRotation.norm(), kind->upAxisRotation.normalized()).toRotationMatrix();
  transform(mesh, up);
  const auto box = bounds(mesh);
  Eigen::Affine3d fit = Eigen::Affine3d::Identity();
  fit.scale(kind->size / box.sizes().maxCoeff());
  fit.translate(-box.center());
  transform(mesh, fit);
  if (mesh.normals.size() != mesh.vertices.size()) computeNormals(mesh);
  if (mesh.uvs.size() != mesh.vertices.size()) sphericalUvs(mesh);
  o.half_height = bounds(mesh).sizes().z() / 2;
  o.mesh = std::move(mesh);
  o.texture = makeTexture(kind->colour, index);
  return o;
}

}  // namespace hocap::synth
