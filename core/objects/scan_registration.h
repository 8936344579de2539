#pragma once
// Finding a known object in a real range scan with no masks and no starting pose: OpenCV's
// point-pair-feature detector (Drost et al., what a user would otherwise run) proposes poses,
// PCL's point-to-plane ICP refines each on the scan points near it, and the candidate that
// puts the most model vertices on the scan wins. Votes alone pick wrong poses in clutter:
// on opencv-doc's rs1 scene the top-voted pose is not the parasaurolophus.
#include <Eigen/Geometry>
#include <vector>

#include "io/mesh_io.h"

namespace hocap::objects {

struct ScanRegistrationParams {
  double sampling_step = 0.04;    // model sampling, relative to its diameter
  double distance_step = 0.05;    // feature quantisation, relative to the diameter
  double scene_fraction = 1.0 / 40;  // every 40th scene point is a reference point
  double inlier_m = 0.002;        // a model vertex within this of the scan is on it
  int icp_iterations = 50;
};

struct ScanRegistration {
  bool found = false;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  double inlier_fraction = 0;  // of the model's vertices (at most the visible share)
  int candidates = 0;
};

// Model and scene with per-vertex normals (computed from the faces where the file has none);
// both in the same unit, which inlier_m is in.
ScanRegistration registerToScan(const io::TriangleMesh& model, const io::TriangleMesh& scene,
                                const ScanRegistrationParams& params = {});

// The share of the model's vertices (posed) within `distance` of a scene point.
double surfaceInlierFraction(const io::TriangleMesh& model, const Eigen::Isometry3d& worldFromObject,
                             const std::vector<Eigen::Vector3f>& scenePoints, double distance);

// Scene points inside the model's bounding box scaled by `scale` about its centre, posed.
std::vector<Eigen::Vector3f> cropToModelBox(const std::vector<Eigen::Vector3f>& scenePoints, const io::TriangleMesh& model,
                                            const Eigen::Isometry3d& worldFromObject, double scale);

// Per-vertex unit normals: the file's when it has them, else area-weighted face normals.
std::vector<Eigen::Vector3f> unitVertexNormals(const io::TriangleMesh& mesh);

}  // namespace hocap::objects
