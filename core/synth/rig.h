#pragma once
// A capture rig like HO-Cap's: 8 RealSense D455-like cameras (640x480) around and above a
// 1.2 x 0.7 m table, all looking into the work volume, with HO-Cap's serials (the first is the
// master), and a HoloLens-like head camera (1280x720) above and behind the table edge.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geometry/pinhole_camera.h"

namespace hocap::synth {

struct RigCamera {
  std::string serial;
  geometry::PinholeCamera camera;
};

std::vector<RigCamera> makeHocapRig();
inline constexpr const char* kHololensSerial = "hololens_kv5h72";
// The PV camera's intrinsics; its pose is per frame (hololensTrajectory).
geometry::PinholeCamera hololensCamera();
// world_from_pv per frame: a head moving smoothly, looking at the work area.
std::vector<Eigen::Isometry3d> hololensTrajectory(int frames, std::uint64_t seed);
// The rig's calibration folder in HO-Cap's v2 layout: intrinsics/<serial>.yaml (and the
// HoloLens'), extrinsics/extrinsics_20231014.yaml with world = tag_1, mano/subject_1.yaml.
void writeRigCalibration(const std::filesystem::path& calibDir, const std::vector<RigCamera>& rig,
                         const geometry::PinholeCamera& pv, const std::vector<double>& betas);

}  // namespace hocap::synth
