// The calibration check on rendered depth: four cameras over a table with a box on it agree;
// one of them moved 1 cm after calibration (its stored pose no longer true) is named.
#include <QtTest>

#include "eval/calibration_check.h"
#include "geometry/rasterizer.h"
#include "geometry/se3.h"

using namespace hocap;

class TestCalibrationCheck : public QObject {
  Q_OBJECT
 private slots:
  void agreeingCamerasPass();
  void aBumpedCameraIsNamed();
};

namespace {

struct Rig {
  std::vector<geometry::PinholeCamera> cameras;
  std::vector<cv::Mat> depth;
  std::vector<std::string> serials;

  // Depth rendered at the true poses; `stored` are the poses the check is given.
  std::vector<geometry::DepthView> views(const std::vector<Eigen::Isometry3d>& stored) const {
    std::vector<geometry::DepthView> out;
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      geometry::PinholeCamera c = cameras[i];
      c.world_from_cam = stored[i];
      out.push_back({&depth[i], nullptr, -1, c});
    }
    return out;
  }
};

Rig renderRig() {
  // A table top (1.2 x 0.7 m) and a 10 cm box, as triangles.
  static const std::vector<Eigen::Vector3f> v{{-0.6f, -0.35f, 0}, {0.6f, -0.35f, 0}, {0.6f, 0.35f, 0}, {-0.6f, 0.35f, 0},
                                              {-0.05f, -0.05f, 0}, {0.05f, -0.05f, 0}, {0.05f, 0.05f, 0}, {-0.05f, 0.05f, 0},
                                              {-0.05f, -0.05f, 0.1f}, {0.05f, -0.05f, 0.1f}, {0.05f, 0.05f, 0.1f}, {-0.05f, 0.05f, 0.1f}};
  static const std::vector<Eigen::Vector3i> f{{0, 1, 2}, {0, 2, 3}, {8, 9, 10}, {8, 10, 11}, {4, 5, 9}, {4, 9, 8},
                                              {5, 6, 10}, {5, 10, 9}, {6, 7, 11}, {6, 11, 10}, {7, 4, 8}, {7, 8, 11}};
  Rig rig;
  Eigen::Matrix3d K;
  K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  const std::vector<Eigen::Vector3d> eyes{{0.7, 0.5, 0.7}, {-0.7, 0.5, 0.7}, {-0.7, -0.5, 0.7}, {0.7, -0.5, 0.7}};
  for (std::size_t i = 0; i < eyes.size(); ++i) {
    geometry::PinholeCamera cam{K, geometry::lookAt(eyes[i], Eigen::Vector3d(0, 0, 0)), 640, 480};
    geometry::Rasterizer r(cam);
    r.clear();
    geometry::RenderMesh m;
    m.vertices = &v;
    m.faces = &f;
    r.draw(m);
    rig.cameras.push_back(cam);
    rig.depth.push_back(r.depthMillimetres());
    rig.serials.push_back("cam" + std::to_string(i));
  }
  return rig;
}

std::vector<Eigen::Isometry3d> truePoses(const Rig& rig) {
  std::vector<Eigen::Isometry3d> p;
  for (const auto& c : rig.cameras) p.push_back(c.world_from_cam);
  return p;
}

}  // namespace

void TestCalibrationCheck::agreeingCamerasPass() {
  const Rig rig = renderRig();
  const auto check = eval::checkCalibration(rig.views(truePoses(rig)), rig.serials);
  QVERIFY(check.suspects.empty());
  QCOMPARE(check.planes.size(), std::size_t(4));
  for (const auto& p : check.planes) {
    QVERIFY(p.found);
    QVERIFY2(p.angle_deg < 0.3 && std::abs(p.offset_mm) < 1.0, p.serial.c_str());
  }
  QCOMPARE(check.pairs.size(), std::size_t(6));
  for (const auto& p : check.pairs) QVERIFY2(p.median_mm < 2.0, (p.a + p.b).c_str());
}

void TestCalibrationCheck::aBumpedCameraIsNamed() {
  const Rig rig = renderRig();
  auto stored = truePoses(rig);
  // cam2 was knocked 1 cm down and turned 1 degree after calibration: its stored pose is the old one.
  Eigen::Isometry3d bump(Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitX()));
  bump.translation() = Eigen::Vector3d(0, 0, 0.01);
  stored[2] = bump * stored[2];
  const auto check = eval::checkCalibration(rig.views(stored), rig.serials);
  QCOMPARE(check.suspects, std::vector<std::string>{"cam2"});
  QVERIFY(std::abs(check.planes[2].offset_mm) > 5.0);
  const auto j = check.toJson();
  QCOMPARE(j["suspects"][0].get<std::string>(), std::string("cam2"));
}

QTEST_GUILESS_MAIN(TestCalibrationCheck)
#include "test_calibration_check.moc"
