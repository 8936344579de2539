#include "synth/rig.h"

#include <cmath>
#include <random>

#include "geometry/se3.h"
#include "io/calibration.h"

namespace hocap::synth {

std::vector<RigCamera> makeHocapRig() {
  static const char* serials[] = {"105322251564", "043422252387", "037522251142", "105322251225",
                                  "108222250342", "117222250549", "046122250168", "115422250549"};
  std::vector<RigCamera> rig;
  for (int i = 0; i < 8; ++i) {
    // An ellipse around the table, alternating high and low, as rigs are built to see both
    // the top of objects and under the hands.
    const double a = 2 * M_PI * i / 8 + 0.2;
    const Eigen::Vector3d eye(0.95 * std::cos(a), 0.75 * std::sin(a), i % 2 ? 0.55 : 0.85);
    const Eigen::Vector3d target(0.15 * std::cos(a + 1.0), 0.1 * std::sin(a), 0.12);
    RigCamera c;
    c.serial = serials[i];
    c.camera.width = 640;
    c.camera.height = 480;
    // D455-like colour intrinsics at 640x480, with the spread between units real rigs show.
    c.camera.K << 381.5 + 2.1 * i, 0, 319.2 + 0.9 * ((i * 5) % 7 - 3), 0, 381.0 + 2.0 * i, 241.6 - 0.7 * ((i * 3) % 5 - 2), 0, 0, 1;
    c.camera.world_from_cam = geometry::lookAt(eye, target);
    rig.push_back(c);
  }
  return rig;
}

geometry::PinholeCamera hololensCamera() {
  geometry::PinholeCamera c;
  c.width = 1280;
  c.height = 720;
  c.K << 1000.0, 0, 629.4, 0, 1000.0, 339.3, 0, 0, 1;
  return c;
}

std::vector<Eigen::Isometry3d> hololensTrajectory(int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x4f1bbcdcbfa53e0bULL);
  std::uniform_real_distribution<double> phase(0, 2 * M_PI);
  const double p1 = phase(rng), p2 = phase(rng), p3 = phase(rng);
  std::vector<Eigen::Isometry3d> out;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;  // seconds at 30 fps
    // A seated head: slow sway of a few centimetres, gaze wandering over the table.
    const Eigen::Vector3d eye(0.04 * std::sin(0.7 * t + p1), -0.62 + 0.03 * std::sin(0.5 * t + p2), 0.62 + 0.02 * std::sin(0.9 * t + p3));
    const Eigen::Vector3d target(0.12 * std::sin(0.4 * t + p2), 0.02 * std::cos(0.3 * t + p1), 0.08);
    out.push_back(geometry::lookAt(eye, target));
  }
  return out;
}

void writeRigCalibration(const std::filesystem::path& calib, const std::vector<RigCamera>& rig,
                         const geometry::PinholeCamera& pv, const std::vector<double>& betas) {
  using Iso = Eigen::Isometry3d;
  for (const auto& c : rig) {
    io::CameraIntrinsics intr;
    intr.serial = c.serial;
    intr.color = {c.camera.width, c.camera.height, c.camera.K(0, 0), c.camera.K(1, 1), c.camera.K(0, 2), c.camera.K(1, 2), {0, 0, 0, 0, 0}};
    intr.depth = intr.color;  // depth is registered to colour
    intr.depth2color = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    io::writeIntrinsicsYaml(calib / "intrinsics" / (c.serial + ".yaml"), intr);
  }
  io::CameraIntrinsics hl;
  hl.serial = kHololensSerial;
  hl.color = {pv.width, pv.height, pv.K(0, 0), pv.K(1, 1), pv.K(0, 2), pv.K(1, 2), {0, 0, 0, 0, 0}};
  hl.depth = hl.color;
  hl.depth2color = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  io::writeIntrinsicsYaml(calib / "intrinsics" / (std::string(kHololensSerial) + ".yaml"), hl);
  // World = tag_1; the master is the first camera: tag_1's entry is master_from_world.
  io::Extrinsics e;
  e.rs_master = rig.front().serial;
  const Iso masterFromWorld = rig.front().camera.world_from_cam.inverse();
  for (const auto& c : rig) e.entries.emplace_back(c.serial, io::toRigid34(masterFromWorld * c.camera.world_from_cam));
  Iso tag0 = Iso::Identity();
  tag0.translation() << 0.3, 0.2, 0.0;
  e.entries.emplace_back("tag_0", io::toRigid34(masterFromWorld * tag0));
  e.entries.emplace_back("tag_1", io::toRigid34(masterFromWorld));
  io::writeExtrinsicsYaml(calib / "extrinsics" / "extrinsics_20231014.yaml", e);
  io::writeManoBetasYaml(calib / "mano" / "subject_1.yaml", betas);
}

}  // namespace hocap::synth
