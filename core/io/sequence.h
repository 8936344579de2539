#pragma once
// The data model of one recording: cameras with calibration, frames, objects, hands.
// loadSequence() reads the v2 layout (meta.yaml + YAML calibration) or the v1 layout
// (meta.json + JSON calibration) and never throws for bad content: every problem is listed
// with its file, and what is valid (the other cameras, objects...) is still returned.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/problem.h"
#include "io/sequence_meta.h"
#include "io/layout_paths.h"

namespace hocap::io {

enum class CameraKind { RealSense, HoloLens };
enum class Layout { V1, V2 };

struct Camera {
  std::string serial;
  CameraKind kind = CameraKind::RealSense;
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<double> distortion;  // stored, not applied (as in the HO-Cap toolkit)
  // RealSense: the fixed rig pose. HoloLens: it moves with the head (poses_pv per frame).
  std::optional<Eigen::Isometry3d> world_from_cam;
};

struct SequenceObject {
  std::string id;    // G01_1
  std::string name;  // from the HO-Cap object list; empty if the id is not in it
  std::filesystem::path textured_mesh;
  std::filesystem::path cleaned_mesh;  // cleaned_mesh_10000.obj: optimisation and ADD/ADD-S
};

struct Sequence {
  std::filesystem::path folder;        // <root>/subject_N/<date>
  std::filesystem::path dataset_root;  // folder/../..
  Layout layout = Layout::V2;
  SequenceMeta meta;
  std::vector<Camera> realsense;       // in meta order; cameras whose calibration failed are left out
  std::optional<Camera> hololens;
  std::vector<SequenceObject> objects;
  std::vector<double> betas;           // 10 MANO shape values of the subject; empty if unreadable

  int numFrames() const { return meta.num_frames; }
  std::filesystem::path calibrationDir() const { return dataset_root / io::paths::kCalibration; }
  std::filesystem::path modelsDir() const { return dataset_root / "models"; }
  std::filesystem::path processedDir() const { return folder / io::paths::kProcessed; }
  std::filesystem::path cameraDir(const std::string& serial) const { return folder / serial; }
  std::filesystem::path colorPath(const std::string& serial, int frame) const;
  std::filesystem::path depthPath(const std::string& serial, int frame) const;
  std::filesystem::path labelPath(const std::string& serial, int frame) const;
  const Camera* camera(const std::string& serial) const;
};

// The subject's MANO shape file: calibration/mano/subject_N.yaml (v2) or
// calibration/mano/<subject>/mano.json (v1).
std::filesystem::path manoShapePath(const Sequence& seq);

struct SequenceLoad {
  std::optional<Sequence> sequence;  // absent only when meta itself cannot be read
  Problems problems;
};

SequenceLoad loadSequence(const std::filesystem::path& folder);

std::string frameId(int frame);  // 6 digits, zero padded

}  // namespace hocap::io
