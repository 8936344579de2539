#pragma once
// "Add object": read a mesh (any format assimp reads), guess its units from its size, register
// it with the units the user confirmed, and bake its SDF grid for the trackers ahead of time.
#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include "io/mesh_io.h"
#include "objects/object_registry.h"
#include "sdf/sdf_grid.h"

namespace hocap::objects {

enum class Units { Millimetres, Metres };

double unitsScale(Units units);           // to metres: 0.001 or 1
const char* unitsName(Units units);       // "mm" or "m"
std::optional<Units> parseUnits(const std::string& text);  // "mm" | "m"

struct UnitsProposal {
  Units units = Units::Metres;
  double extent = 0;  // largest bounding-box side, in the file's own units
};

// No object handled in a hand is 5 m long, nor 5 mm: a largest side over 5 means millimetres.
UnitsProposal proposeUnits(const io::TriangleMesh& mesh);

struct MeshInspection {
  std::filesystem::path file;
  int vertices = 0;
  int faces = 0;
  UnitsProposal proposal;
};
// Throws io::FormatError naming the file when it cannot be read as a mesh.
MeshInspection inspectMesh(const std::filesystem::path& file);

// A record for a user's mesh: the same absolute file as textured and cleaned mesh.
ObjectRecord recordForMesh(const std::filesystem::path& mesh, const std::string& id, const std::string& name, Units units);

// Where the SDF grids are cached: the pipeline's cache (pipeline::defaultCacheDir()/sdf), so
// the stages find the baked grids.
std::filesystem::path defaultSdfCacheDir();

struct SdfBakeResult {
  bool cancelled = false;
  sdf::SdfGrid grid;  // empty when cancelled
  std::filesystem::path cache_file;
};

// Loads the record's cleaned mesh (textured if it has none), scales it to metres and bakes (or
// loads) its grid in `cacheDir`. Safe on a background thread: it touches no registry. `cancel`
// is looked at between loading, baking and returning; a bake under way runs to its end (its
// grid is still cached for later) and the result is then dropped. Throws io::FormatError.
SdfBakeResult bakeObjectSdf(const ObjectRecord& record, const std::filesystem::path& datasetRoot,
                            const std::atomic<bool>& cancel, const std::filesystem::path& cacheDir = defaultSdfCacheDir());

}  // namespace hocap::objects
