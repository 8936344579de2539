#pragma once
// How deep each hand goes into the objects, frame by frame: the deepest posed MANO vertex inside
// any object's signed distance field. The joint stage exists to bring this down; the
// evaluation measures it the same way for every annotation set.
#include <array>
#include <filesystem>
#include <optional>
#include <vector>

#include "eval/annotation_sets.h"
#include "sdf/sdf_grid.h"

namespace hocap::eval {

using PenetrationSeries = std::array<std::vector<std::optional<double>>, 2>;  // [side][frame], m

// Each object's field from its cleaned mesh, baked once and cached in `cacheDir`/sdf as the
// joint stage's are (the same grids measure what that stage optimised).
class ObjectFields {
 public:
  ObjectFields(const pipeline::SceneMeshes& scene, const std::filesystem::path& cacheDir);
  const std::vector<const sdf::SdfGrid*>& grids() const { return pointers_; }

 private:
  std::vector<sdf::SdfGrid> grids_;
  std::vector<const sdf::SdfGrid*> pointers_;
};

// grids[k]: object k's field (the cleaned mesh's, as the joint stage uses). Nothing where the
// hand has no pose or no object has one.
PenetrationSeries penetrationOf(const AnnotationSet& set, const pipeline::SceneMeshes& scene, const std::vector<const sdf::SdfGrid*>& grids);
// Mean over every hand-frame with a value (m), 0 if none.
double meanPenetration(const PenetrationSeries& series);

}  // namespace hocap::eval
