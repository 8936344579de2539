// Annotation files round-trip bit-exactly against files numpy wrote (the shared HO-Cap tree),
// and numpy reads ours with the release's keys, dtypes and shapes.
#include <QtTest>

#include "io/annotation_files.h"
#include "io/format_error.h"
#include "io/npz.h"
#include "test_support.h"

using namespace hocap;

class TestAnnotationFiles : public QObject {
  Q_OBJECT
 private slots:
  void posesRoundTripByteForByte();
  void everyNpyOfTheTreeRewritesIdentically();
  void labelRoundTripBitExact();
  void handmarksRoundTrip();
  void posesPvBothLayouts();
  void wrongDTypeOrShapeNamed();
  void labelMissingKeyNamed();
  void poseQuaternionOrderIsXyzw();
  void hostileLabelMembersRefused_data();
  void hostileLabelMembersRefused();
};

using hocap::test::qs;

void TestAnnotationFiles::posesRoundTripByteForByte() {
  const auto seq = test::sequenceIn(test::sharedTree());
  test::TempDir dir("poses");
  const auto o = io::readPosesO(seq / "poses_o.npy", 2, 3);
  io::writePosesO(dir.path() / "poses_o.npy", o);
  QVERIFY(io::readFileBytes(dir.path() / "poses_o.npy") == io::readFileBytes(seq / "poses_o.npy"));
  const auto m = io::readPosesM(seq / "poses_m.npy", 3);
  io::writePosesM(dir.path() / "poses_m.npy", m);
  QVERIFY(io::readFileBytes(dir.path() / "poses_m.npy") == io::readFileBytes(seq / "poses_m.npy"));
}

void TestAnnotationFiles::everyNpyOfTheTreeRewritesIdentically() {
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::sharedTree())) {
    if (e.path().extension() != ".npy") continue;
    const auto bytes = io::readFileBytes(e.path());
    QVERIFY2(io::serializeNpy(io::parseNpy(bytes, e.path().string())) == bytes, qPrintable(QString::fromStdString(e.path().string())));
    ++n;
  }
  QVERIFY(n >= 3);  // poses_o, poses_m, poses_pv
}

void TestAnnotationFiles::labelRoundTripBitExact() {
  const auto seq = test::sequenceIn(test::sharedTree());
  test::TempDir dir("label");
  const auto original = seq / "043422252387" / "label_000001.npz";
  const io::LabelFrame l = io::readLabelFrame(original, 480, 640);
  QCOMPARE(l.obj_poses.size(), std::size_t{2});
  QCOMPARE(l.obj_class_inds, (std::vector<std::int64_t>{0, 53}));
  QCOMPARE(l.obj_class_names[1], std::string("mustard_bottle"));
  QCOMPARE(l.hand_joints_2d[1][0][0], std::int64_t{-1});  // left hand absent
  QCOMPARE(int(l.seg_mask.at<std::uint8_t>(320, 420)), 5);
  const auto copy = dir.path() / "label_000001.npz";
  io::writeLabelFrame(copy, l);
  const io::LabelFrame again = io::readLabelFrame(copy, 480, 640);
  QVERIFY(again.cam_K == l.cam_K);
  QVERIFY(again.obj_poses == l.obj_poses);
  QVERIFY(again.hand_joints_3d == l.hand_joints_3d);
  QVERIFY(again.hand_joints_2d == l.hand_joints_2d);
  QCOMPARE(cv::countNonZero(again.seg_mask != l.seg_mask), 0);
  // numpy: the same keys, and every array equal in dtype, shape and bits to the original.
  const auto r = test::runPython(R"(
import sys, numpy as np
a, b = np.load(sys.argv[1]), np.load(sys.argv[2])
assert sorted(a.files) == sorted(b.files), (a.files, b.files)
for k in a.files:
  assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape, (k, a[k].dtype, b[k].dtype, a[k].shape, b[k].shape)
  assert a[k].tobytes() == b[k].tobytes(), k
assert b['seg_mask'].dtype == np.uint8 and b['hand_joints_2d'].dtype == np.int64 and b['obj_poses'].dtype == np.float32
print('ok'))", {qs(original), qs(copy)});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
}

void TestAnnotationFiles::handmarksRoundTrip() {
  const auto seq = test::sequenceIn(test::sharedTree());
  test::TempDir dir("handmarks");
  const auto src = seq / "processed" / "hand_detection" / "mp_handmarks_results.npz";
  const auto z = io::readNpz(src);
  QCOMPARE(z.keys().size(), std::size_t{8});
  io::writeNpz(dir.path() / "h.npz", z);
  const auto r = test::runPython(R"(
import sys, numpy as np
a, b = np.load(sys.argv[1]), np.load(sys.argv[2])
assert a.files == b.files
assert all(a[k].dtype == b[k].dtype == np.int64 and np.array_equal(a[k], b[k]) for k in a.files)
print('ok'))", {qs(src), qs(dir.path() / "h.npz")});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
}

void TestAnnotationFiles::posesPvBothLayouts() {
  test::TempDir dir("pv");
  const auto r = test::runPython(R"(
import sys, numpy as np
m = np.tile(np.eye(4), (4, 1, 1)); m[:, 0, 3] = np.arange(4) * 0.1
np.save(sys.argv[1] + '/pv44.npy', m.astype(np.float32))
)", {qs(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  const auto poses = io::readPosesPv(dir.path() / "pv44.npy", 4);
  QCOMPARE(poses.size(), std::size_t{4});
  QVERIFY(std::abs(poses[3].translation().x() - 0.3) < 1e-6);
  io::writePosesPv(dir.path() / "pv7.npy", poses);
  const auto back = io::readPosesPv(dir.path() / "pv7.npy", 4);
  QVERIFY((back[3].matrix() - poses[3].matrix()).cwiseAbs().maxCoeff() < 1e-6);
  const auto check = test::runPython("import sys, numpy as np; a = np.load(sys.argv[1]); assert a.shape == (4, 7) and a.dtype == np.float32, a.shape",
                                     {qs(dir.path() / "pv7.npy")});
  QVERIFY2(check.exitCode == 0, qPrintable(check.err));
}

void TestAnnotationFiles::wrongDTypeOrShapeNamed() {
  test::TempDir dir("poses-bad");
  const auto r = test::runPython(R"(
import sys, numpy as np
np.save(sys.argv[1] + '/poses_o.npy', np.zeros((2, 3, 7), np.float64))
np.save(sys.argv[1] + '/poses_m.npy', np.zeros((2, 3, 48), np.float32))
)", {qs(dir.path())});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  try {
    io::readPosesO(dir.path() / "poses_o.npy", 2, 3);
    QFAIL("float64 poses_o accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("poses_o.npy") && QString(e.what()).contains("float64"), e.what());
  }
  try {
    io::readPosesM(dir.path() / "poses_m.npy", 3);
    QFAIL("(2,3,48) poses_m accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("(2, 3, 48)") && QString(e.what()).contains("(2, 3, 51)"), e.what());
  }
}

void TestAnnotationFiles::labelMissingKeyNamed() {
  test::TempDir dir("label-bad");
  io::NpzArchive z;
  z.set("cam_K", io::NpyArray::from<float>({3, 3}, std::vector<float>(9, 0.f)));
  io::writeNpz(dir.path() / "label_000000.npz", z);
  try {
    io::readLabelFrame(dir.path() / "label_000000.npz");
    QFAIL("label without obj_poses accepted");
  } catch (const io::FormatError& e) {
    QVERIFY2(QString(e.what()).contains("label_000000.npz") && QString(e.what()).contains("obj_poses"), e.what());
  }
}

void TestAnnotationFiles::poseQuaternionOrderIsXyzw() {
  // 90 degrees about z: xyzw = (0, 0, sin45, cos45).
  const float v[7] = {0.f, 0.f, std::sqrt(0.5f), std::sqrt(0.5f), 1.f, 2.f, 3.f};
  const auto t = io::poseFromXyzwT(v);
  QVERIFY((t * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 3)).norm() < 1e-6);
  float out[7];
  io::poseToXyzwT(t, out);
  for (int i = 0; i < 7; ++i) QVERIFY(std::abs(out[i] - v[i]) < 1e-6f);
}

// A real label file with one member replaced, read as the GUI reads it (no image size) and as the
// pipeline does (the camera's). Before: (2^31, 0) became a cv::Mat of INT_MIN rows (cv::Exception,
// which no caller expects), (9000, 1) was accepted, and the overflowing '<U' dtype parsed and
// made strings() read from an empty buffer (SIGSEGV).
void TestAnnotationFiles::hostileLabelMembersRefused_data() {
  QTest::addColumn<QString>("key");
  QTest::addColumn<QString>("header");  // the npy header dict of the replacing member (no data)
  QTest::addColumn<QString>("words");
  QTest::newRow("seg_mask rows past int") << "seg_mask" << "{'descr': '|u1', 'fortran_order': False, 'shape': (2147483648, 0), }"
                                          << "seg_mask: shape (2147483648, 0) is larger than 8192 x 8192";
  QTest::newRow("seg_mask rows wrap to 4") << "seg_mask" << "{'descr': '|u1', 'fortran_order': False, 'shape': (4294967300, 0), }"
                                           << "larger than 8192";
  QTest::newRow("seg_mask taller than any camera") << "seg_mask" << "{'descr': '|u1', 'fortran_order': False, 'shape': (9000, 0), }"
                                                   << "larger than 8192";
  QTest::newRow("obj_class_names U overflow")
      << "obj_class_names" << "{'descr': '<U2305843009213693952', 'fortran_order': False, 'shape': (2,), }" << "larger than numpy allows";
}

void TestAnnotationFiles::hostileLabelMembersRefused() {
  QFETCH(QString, key);
  QFETCH(QString, header);
  QFETCH(QString, words);
  test::TempDir dir("label-hostile");
  const auto path = dir.path() / "label_000001.npz";
  const auto r = test::runPython(R"(
import sys, struct, zipfile
src, dst, key, header = sys.argv[1:5]
header += ' ' * ((64 - (10 + len(header) + 1) % 64) % 64) + '\n'
with zipfile.ZipFile(src) as z:
    members = {n: z.read(n) for n in z.namelist()}
members[key + '.npy'] = b'\x93NUMPY\x01\x00' + struct.pack('<H', len(header)) + header.encode()
with zipfile.ZipFile(dst, 'w', zipfile.ZIP_DEFLATED) as z:
    for n, b in members.items(): z.writestr(n, b)
)", {qs(test::sequenceIn(test::sharedTree()) / "043422252387" / "label_000001.npz"), qs(path), key, header});
  QVERIFY2(r.exitCode == 0, qPrintable(r.err));
  for (const auto& [height, width] : {std::pair{-1, -1}, std::pair{480, 640}}) {
    try {
      const auto l = io::readLabelFrame(path, height, width);
      QFAIL(qPrintable(QStringLiteral("accepted with a %1 x %2 mask").arg(l.seg_mask.rows).arg(l.seg_mask.cols)));
    } catch (const io::FormatError& e) {
      QVERIFY2(QString(e.what()).contains("label_000001.npz"), e.what());
      if (height < 0) QVERIFY2(QString(e.what()).contains(words), e.what());
    }
  }
}

QTEST_GUILESS_MAIN(TestAnnotationFiles)
#include "test_annotation_files.moc"
