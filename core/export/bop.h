#pragma once
// The annotation as a BOP dataset (bop.felk.cvut.cz, "BOP format"), so that 6D object pose
// estimators and the BOP toolkit train and evaluate on it as on any BOP dataset. One BOP scene
// per RealSense camera (scene id = camera index + 1, scenes.json maps ids to serials), image id
// = frame index:
//   camera.json, scenes.json, README.txt
//   models/models_info.json, models/obj_XXXXXX.ply (mm), models/hocap_objects.json (obj_id ->
//     HO-Cap id, name, class index); obj_id = obj_class_inds + 1 (hocap-objects.tsv row + 1)
//   test/<scene:06d>/scene_camera.json  cam_K (row-major 9), depth_scale, cam_R_w2c, cam_t_w2c (mm)
//   test/<scene:06d>/scene_gt.json      {im_id: [{cam_R_m2c (row-major 9), cam_t_m2c (mm), obj_id}]}
//   test/<scene:06d>/scene_gt_info.json bbox_obj, bbox_visib [x, y, w, h], px_count_all,
//                                       px_count_valid, px_count_visib, visib_fract
//   test/<scene:06d>/rgb/XXXXXX.jpg, depth/XXXXXX.png (mm, depth_scale 1), mask/ and mask_visib/
//     XXXXXX_YYYYYY.png (image, gt index): mask = the object rendered alone at its label pose,
//     mask_visib = its seg_mask pixels.
// Poses in the JSON are printed so that they read back to the same doubles.
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include "export/export_input.h"

namespace hocap::exporting {

inline constexpr const char* kBopSplit = "test";

struct BopGt {
  int obj_id = 0;
  Eigen::Isometry3d cam_from_model = Eigen::Isometry3d::Identity();  // metres
};

struct BopImageCamera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  double depth_scale = 1.0;
  std::optional<Eigen::Isometry3d> cam_from_world;  // metres; absent if the file has no w2c
};

struct BopScene {
  std::map<int, BopImageCamera> cameras;    // by image id
  std::map<int, std::vector<BopGt>> gt;     // by image id, in gt index order
};

std::filesystem::path bopSceneDir(const std::filesystem::path& out, int sceneId);
// `threads` only overlaps the work (rendering, file flushes): the files do not depend on it.
ExportSummary exportBop(const ExportInput& in, const std::filesystem::path& out, const ExportProgress& progress = {}, int threads = 1);
// Reads a scene's scene_camera.json and scene_gt.json back (mm to m); throws io::FormatError.
BopScene readBopScene(const std::filesystem::path& sceneDir);

}  // namespace hocap::exporting
