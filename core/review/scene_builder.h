#pragma once
// Builds what the 3D view draws from an opened sequence: the setup once (rig, meshes, hand
// topology) and a frame on demand (the fused cloud at a level of detail, the poses of that
// frame). buildSceneFrame is a pure function of (data, frame, detail) so the GUI can run it on
// a worker thread and drop stale frames.
#include "review/review_data.h"
#include "review/scene_frame.h"

namespace hocap::review {

// Coarse while playing or dragging (software GL stays interactive), fine when paused.
enum class CloudDetail { Coarse, Fine };

struct CloudSampling {
  int stride = 4;       // every stride-th depth pixel in each direction
  double voxel = 0.01;  // metres; one point per voxel
};
CloudSampling cloudSampling(CloudDetail detail);

// Meshes that fail to load are left empty and reported in `problems`.
SceneSetup buildSceneSetup(const ReviewData& data, io::Problems* problems = nullptr);
// Views whose depth cannot be read are left out of the cloud (the camera grid names them).
SceneFrame buildSceneFrame(const ReviewData& data, int frame, CloudDetail detail);

}  // namespace hocap::review
