#pragma once
// How deep each hand goes into the objects, frame by frame: the deepest posed MANO vertex inside
// any object's signed distance field. The joint stage exists to bring this down; the
// evaluation measures it the same way for every annotation set.
#include <array>
#include <optional>
#include <vector>

#include "eval/annotation_sets.h"
#include "sdf/sdf_grid.h"

namespace hocap::eval {

using PenetrationSeries = std::array<std::vector<std::optional<double>>, 2>;  // [side][frame], m

// grids[k]: object k's field (the cleaned mesh's, as the joint stage uses). Nothing where the
// hand has no pose or no object has one.
PenetrationSeries penetrationOf(const AnnotationSet& set, const pipeline::SceneMeshes& scene, const std::vector<const sdf::SdfGrid*>& grids);
// Mean over every hand-frame with a value (m), 0 if none.
double meanPenetration(const PenetrationSeries& series);

}  // namespace hocap::eval
