#include "synth/rig.h"

#include <cmath>
#include <random>

#include "geometry/se3.h"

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

}  // namespace hocap::synth
