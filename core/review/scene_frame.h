#pragma once
// What the 3D view shows, as plain data: the rig and meshes of a sequence (SceneSetup, built
// once when it opens) and the content of one frame (SceneFrame: the fused point cloud, every
// object's pose, both hands' posed MANO vertices, the HoloLens pose). Built in background
// threads by SceneBuilder; the GUI only draws it, so the 3D view can drop frames while the
// camera grid keeps the playback pace.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/depth_points.h"
#include "io/mesh_io.h"

namespace hocap::review {

struct SceneCamera {
  std::string serial;
  bool hololens = false;
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  // RealSense: fixed. HoloLens: the pose of the sequence's first frame that has one (it moves:
  // SceneFrame::world_from_hololens has the pose of each frame).
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  bool posed = true;  // false: no extrinsics (or no HoloLens pose at all): not drawn
};

struct SceneObject {
  std::string id;    // G01_1
  std::string name;  // from the object list; may be empty
  io::TriangleMesh mesh;  // the textured mesh where it loads (uvs + texture), else the cleaned one
  std::array<std::uint8_t, 3> rgb{200, 200, 200};  // the object's overlay colour in every view
};

struct SceneSetup {
  std::vector<SceneCamera> cameras;   // RealSense in meta order, then the HoloLens
  std::vector<SceneObject> objects;   // meta object_ids order
  // Triangles of the MANO hand per side (0 right, 1 left); empty if the side has no model.
  std::array<std::vector<Eigen::Vector3i>, 2> hand_faces;
  std::array<std::array<std::uint8_t, 3>, 2> hand_rgb{{{230, 120, 60}, {60, 140, 230}}};
  geometry::AlignedBox table = geometry::hocapWorkVolume();  // world metres, Z up
};

struct SceneFrame {
  int frame = -1;
  // The fused cloud of all RealSense depth images in world metres, at the level of detail asked
  // for (voxel size), with each point's colour from its view's image.
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<std::uint8_t, 3>> rgb;  // same length as points
  std::vector<std::optional<Eigen::Isometry3d>> world_from_object;  // per SceneSetup object; empty = no pose
  std::array<std::vector<Eigen::Vector3f>, 2> hand_vertices;        // world; empty = no hand this frame
  std::optional<Eigen::Isometry3d> world_from_hololens;
};

}  // namespace hocap::review
