#pragma once
// Visible-surface agreement of an object pose with the depth images: the SDF score only asks
// whether the points seen lie on the surface, so an object seen from one side (coming into
// view, mostly hidden) can slide along what is seen and still fit. Where a camera sees past a
// surface the pose puts in front of it, the object cannot be there: the share of such surface
// samples is the second half of object-track's judgement of a pose.
#include <Eigen/Geometry>
#include <vector>

#include "io/mesh_io.h"
#include "io/sequence.h"
#include "pipeline/object_cloud.h"

namespace hocap::pipeline {

struct SurfaceSamples {
  std::vector<Eigen::Vector3d> points, normals;  // object frame; normals outward, unit
};

// About `count` of the mesh's vertices with their normals (spread by taking every n-th).
SurfaceSamples surfaceSamples(const io::TriangleMesh& mesh, int count = 600);

// Of the samples facing a RealSense camera, inside its image on a valid depth pixel: the share
// that lie more than `margin` nearer than the depth measured there (the camera saw past them).
// Nearer depth (a hand, another object, the object's own other side) is no disagreement.
// 0 when no sample could be checked.
double seenThroughShare(const io::Sequence& seq, const FrameImages& images, const SurfaceSamples& samples,
                        const Eigen::Isometry3d& worldFromObject, double margin = 0.015);

}  // namespace hocap::pipeline
