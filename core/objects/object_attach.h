#pragma once
// A registered object put into a recording, so that it can be prompted and annotated there: its
// id appended to meta.yaml's object_ids, and its meshes written where every stage looks for
// them (models/<id>/cleaned_mesh_10000.obj and textured_mesh.obj) in metres, the registry's
// units applied once here so that no stage has to know a mesh came in millimetres.
#include <filesystem>
#include <vector>

#include "io/sequence.h"
#include "objects/object_registry.h"

namespace hocap::objects {

// HO-Cap labels objects 1..4 in its seg masks (and the paper's rig never held more).
inline constexpr int kMaxObjectsPerSequence = 4;

struct AttachedObject {
  std::filesystem::path meta_backup;          // meta.yaml as it was, next to it
  std::vector<std::filesystem::path> written;  // the mesh files (none when models/<id>/ had them)
};

// Throws io::FormatError naming the file and what is wrong: a v1 recording (meta.json), the id
// already in it, already kMaxObjectsPerSequence objects, a mesh that cannot be read, an
// object_ids that cannot be edited in place. meta.yaml is unchanged when it throws (it is
// written last, atomically, after its backup); mesh files already written stay, as the
// object's meshes for a later try.
AttachedObject attachObject(const io::Sequence& seq, const ObjectRecord& record);

}  // namespace hocap::objects
