#include "objects/object_attach.h"

#include <system_error>

#include "io/atomic_write.h"
#include "io/format_error.h"
#include "io/mesh_io.h"
#include "io/npy.h"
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
  // The file as it is now, not as it was when `seq` was loaded: another window or
  // `hocap objects attach` may have added one meanwhile.
  std::vector<std::string> ids = io::readMetaYaml(meta).object_ids;
  for (const auto& id : ids)
    if (id == record.id) throw io::FormatError(meta, record.id + " is already one of its objects");
  if (static_cast<int>(ids.size()) >= kMaxObjectsPerSequence)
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
    io::writeObj(cleaned, c);
    out.written.push_back(cleaned);
    if (!fs::exists(textured)) {
      // Its texture only with it: a textured_mesh.obj already there keeps the image it names.
      std::string texture;
      if (!t.texture.empty() && fs::exists(t.texture)) {
        texture = "textured_mesh_0" + t.texture.extension().string();
        // Through writeFileAtomic, not a copy to a fixed ".part" name: no planted file or link
        // beside it is written through, and the copy is on disk before its name is.
        io::writeFileAtomic(models / texture, io::readFileBytes(t.texture));
        out.written.push_back(models / texture);
      }
      io::writeObj(textured, t, texture);
      out.written.push_back(textured);
    }
  }

  ids.push_back(record.id);
  out.meta_backup = seq.folder / ("meta.yaml.bak-" + io::utcStamp(std::chrono::system_clock::now(), io::StampStyle::Compact));
  io::writeFileAtomic(out.meta_backup, io::readFileBytes(meta));
  io::rewriteObjectIds(meta, ids);
  return out;
}

}  // namespace hocap::objects
