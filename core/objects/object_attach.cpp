#include "objects/object_attach.h"

#include <system_error>

#include "io/format_error.h"
#include "io/mesh_io.h"
#include "io/sequence_meta.h"
#include "io/utc_time.h"

namespace hocap::objects {
namespace fs = std::filesystem;
namespace {

io::TriangleMesh inMetres(const fs::path& file, double scale) {
  io::TriangleMesh mesh = io::loadMesh(file);
  for (auto& v : mesh.vertices) v *= static_cast<float>(scale);
  return mesh;
}

}  // namespace

AttachedObject attachObject(const io::Sequence& seq, const ObjectRecord& record) {
  const fs::path meta = seq.folder / "meta.yaml";
  if (seq.layout != io::Layout::V2)
    throw io::FormatError(seq.folder / "meta.json", "objects can be added to v2 recordings (meta.yaml) only");
  for (const auto& id : seq.meta.object_ids)
    if (id == record.id) throw io::FormatError(meta, record.id + " is already one of its objects");
  if (static_cast<int>(seq.meta.object_ids.size()) >= kMaxObjectsPerSequence)
    throw io::FormatError(meta, "already holds " + std::to_string(kMaxObjectsPerSequence) + " objects, HO-Cap's most (its masks label 1..4)");

  AttachedObject out;
  const fs::path models = seq.modelsDir() / record.id;
  const fs::path cleaned = models / "cleaned_mesh_10000.obj", textured = models / "textured_mesh.obj";
  if (!fs::exists(cleaned)) {
    // Read both before writing either: a bad file leaves the dataset as it was.
    const fs::path cleanedSource = resolveMeshPath(record.cleaned_mesh, seq.dataset_root);
    const fs::path texturedSource = record.textured_mesh.empty() ? cleanedSource : resolveMeshPath(record.textured_mesh, seq.dataset_root);
    const io::TriangleMesh c = inMetres(cleanedSource, record.units_scale);
    const io::TriangleMesh t = texturedSource == cleanedSource ? c : inMetres(texturedSource, record.units_scale);
    std::string texture;
    if (!t.texture.empty() && fs::exists(t.texture)) {
      texture = "textured_mesh_0" + t.texture.extension().string();
      fs::create_directories(models);
      fs::copy_file(t.texture, models / texture, fs::copy_options::overwrite_existing);
      out.written.push_back(models / texture);
    }
    io::writeObj(cleaned, c);
    out.written.push_back(cleaned);
    if (!fs::exists(textured)) {
      io::writeObj(textured, t, texture);
      out.written.push_back(textured);
    }
  }

  std::vector<std::string> ids = io::readMetaYaml(meta).object_ids;
  ids.push_back(record.id);
  out.meta_backup = seq.folder / ("meta.yaml.bak-" + io::utcStamp(std::chrono::system_clock::now(), io::StampStyle::Compact));
  fs::copy_file(meta, out.meta_backup, fs::copy_options::overwrite_existing);
  io::rewriteObjectIds(meta, ids);
  return out;
}

}  // namespace hocap::objects
