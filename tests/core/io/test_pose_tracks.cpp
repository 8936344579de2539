// PoseTracks: HO-Cap's K x N x 7 pose storage by (track, frame): unset is all -1, set/get go
// through the xyzw+t order of the files, values are what the file holds, an index outside the
// tracks throws rather than reading another object's pose, and a file round-trips.
#include <QtTest>

#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/npy.h"
#include "io/pose_tracks.h"
#include "test_support.h"

using namespace hocap;

class TestPoseTracks : public QObject {
  Q_OBJECT
 private slots:
  void setGetUnset();
  void outsideThrows();
  void fileRoundTrip();
};

namespace {
Eigen::Isometry3d pose(double x, double deg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d(0, 0.6, 0.8)).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, 0.2, 0.3);
  return t;
}
}  // namespace

void TestPoseTracks::setGetUnset() {
  io::PoseTracks t(2, 3);
  QCOMPARE(t.values().size(), std::size_t{42});
  for (float v : t.values()) QCOMPARE(v, -1.f);
  QVERIFY(!t.isSet(1, 2) && !t.get(1, 2));
  t.set(1, 2, pose(0.1, 30));
  QVERIFY(t.isSet(1, 2));
  QVERIFY(t.get(1, 2)->isApprox(pose(0.1, 30), 1e-6));
  // Where the files put it: track-major, then frame, 7 values each, xyzw then t.
  const float* p = t.values().data() + (1 * 3 + 2) * 7;
  QCOMPARE(p, t.at(1, 2));
  QCOMPARE(p[4], 0.1f);
  QVERIFY(!t.isSet(1, 1) && !t.isSet(0, 2));
  t.unset(1, 2);
  QVERIFY(!t.isSet(1, 2));
  QVERIFY_THROWS_EXCEPTION(std::invalid_argument, io::PoseTracks(std::vector<float>(13), 1, 2));
}

void TestPoseTracks::outsideThrows() {
  io::PoseTracks t(2, 3);
  QVERIFY_THROWS_EXCEPTION(std::out_of_range, t.get(2, 0));
  QVERIFY_THROWS_EXCEPTION(std::out_of_range, t.get(0, 3));
  QVERIFY_THROWS_EXCEPTION(std::out_of_range, t.set(-1, 0, pose(0, 0)));
}

void TestPoseTracks::fileRoundTrip() {
  test::TempDir dir("pose-tracks");
  io::PoseTracks t(2, 4);
  t.set(0, 0, pose(0.5, 10));
  t.set(1, 3, pose(-0.5, 170));
  const auto file = dir.path() / "poses_o.npy";
  io::writeNpy(file, io::NpyArray::from<float>({2, 4, 7}, t.values()));
  const auto back = io::readPoseTracks(file, 2, 4);
  QCOMPARE(back.values(), t.values());
  const auto opt = back.toOptional();
  QVERIFY(opt[0][0] && !opt[0][1] && opt[1][3]);
  QVERIFY_THROWS_EXCEPTION(io::FormatError, io::readPoseTracks(file, 3, 4));  // the reader's shape check
}

QTEST_GUILESS_MAIN(TestPoseTracks)
#include "test_pose_tracks.moc"
