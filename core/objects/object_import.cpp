#include "objects/object_import.h"

#include <algorithm>

#include "io/format_error.h"
#include "pipeline/runner.h"
#include "sdf/sdf_bake.h"

namespace hocap::objects {
namespace fs = std::filesystem;

double unitsScale(Units units) { return units == Units::Millimetres ? 0.001 : 1.0; }

const char* unitsName(Units units) { return units == Units::Millimetres ? "mm" : "m"; }

std::optional<Units> parseUnits(const std::string& text) {
  if (text == "mm") return Units::Millimetres;
  if (text == "m") return Units::Metres;
  return std::nullopt;
}

UnitsProposal proposeUnits(const io::TriangleMesh& mesh) {
  UnitsProposal p;
  if (mesh.vertices.empty()) return p;
  Eigen::Vector3f lo = mesh.vertices.front(), hi = lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  p.extent = static_cast<double>((hi - lo).maxCoeff());
  p.units = p.extent > 5.0 ? Units::Millimetres : Units::Metres;
  return p;
}

MeshInspection inspectMesh(const fs::path& file) {
  const auto mesh = io::loadMesh(file);
  MeshInspection out;
  out.file = file;
  out.vertices = static_cast<int>(mesh.vertices.size());
  out.faces = static_cast<int>(mesh.faces.size());
  out.proposal = proposeUnits(mesh);
  return out;
}

ObjectRecord recordForMesh(const fs::path& mesh, const std::string& id, const std::string& name, Units units) {
  ObjectRecord r;
  r.id = id;
  r.name = name;
  // Absolute: a user's mesh lives wherever they keep it, not under a dataset root.
  r.textured_mesh = r.cleaned_mesh = fs::absolute(mesh).lexically_normal();
  r.units_scale = unitsScale(units);
  return r;
}

fs::path defaultSdfCacheDir() { return pipeline::defaultCacheDir() / "sdf"; }

SdfBakeResult bakeObjectSdf(const ObjectRecord& record, const fs::path& datasetRoot, const std::atomic<bool>& cancel,
                            const fs::path& cacheDir) {
  SdfBakeResult out;
  const fs::path& rel = record.cleaned_mesh.empty() ? record.textured_mesh : record.cleaned_mesh;
  if (rel.empty()) throw io::FormatError(record.id, "object has no mesh to bake");
  if (cancel.load()) return {true, {}, {}};
  auto mesh = io::loadMesh(resolveMeshPath(rel, datasetRoot));
  if (record.units_scale != 1.0)
    for (auto& v : mesh.vertices) v *= static_cast<float>(record.units_scale);
  if (cancel.load()) return {true, {}, {}};
  const sdf::BakeOptions options;  // the stages' options, so their cache lookups hit this grid
  out.grid = sdf::loadOrBakeSdf(mesh, options, cacheDir);
  out.cache_file = sdf::sdfCachePath(mesh, options, cacheDir);
  if (cancel.load()) return {true, {}, out.cache_file};
  return out;
}

}  // namespace hocap::objects
