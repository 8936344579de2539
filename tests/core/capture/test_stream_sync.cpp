// Synchronisation by stamps, head-pose interpolation and the conversion of image messages,
// each on inputs whose right answer the test knows.
#include <QtTest>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "capture/frame_writer.h"
#include "capture/pose_interpolation.h"
#include "capture/stream_sync.h"
#include "io/depth_png.h"

using namespace hocap::capture;

namespace {

constexpr std::int64_t kMs = 1'000'000;

std::vector<std::int64_t> stream(int n, std::int64_t period, std::int64_t offset, double jitterMs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> j(-jitterMs * 1e6, jitterMs * 1e6);
  std::vector<std::int64_t> s;
  for (int i = 0; i < n; ++i) s.push_back(1'000'000'000 + i * period + offset + static_cast<std::int64_t>(j(rng)));
  return s;
}

BagImage raw(const cv::Mat& m, const std::string& encoding) {
  BagImage im;
  im.encoding = encoding;
  im.width = m.cols, im.height = m.rows;
  im.step = static_cast<std::uint32_t>(m.cols * m.elemSize());
  im.data.assign(m.data, m.data + m.total() * m.elemSize());
  return im;
}

}  // namespace

class TestStreamSync : public QObject {
  Q_OBJECT
 private slots:
  void nearestWithinHalfAFrame() {
    const std::int64_t p = 33'333'333;
    StreamStamps master{"/m", stream(30, p, 0, 2, 1), 0};
    StreamStamps other{"/o", stream(30, p, 1 * kMs, 2, 2), 0};
    other.stamps_ns.erase(other.stamps_ns.begin() + 12);  // a dropped message
    const auto plan = synchronize(master, {other}, false);
    QCOMPARE(plan.frames.size(), std::size_t{29});
    QCOMPARE(plan.dropped, std::size_t{1});
    QVERIFY(std::abs(plan.fps - 30.0) < 0.5);
    for (const auto& f : plan.frames) {
      QVERIFY(f.master != 12);
      // Message i of the master pairs with message i of the other (i-1 after the drop).
      const long expected = static_cast<long>(f.master) - (f.master > 12 ? 1 : 0);
      QCOMPARE(f.picks[0], expected);
    }
    const auto& s = plan.streams[1];
    QCOMPARE(s.frames_without, std::size_t{1});
    QCOMPARE(s.tolerance_ns, medianPeriod(master.stamps_ns) / 2);
    QVERIFY(std::llabs(s.tolerance_ns - p / 2) < 2 * kMs);
    QVERIFY(std::abs(s.offset_mean_ms - 1.0) < 1.5);
    QVERIFY(s.offset_max_abs_ms < 5.5);
    // Kept with the gap marked instead.
    const auto kept = synchronize(master, {other}, true);
    QCOMPARE(kept.frames.size(), std::size_t{30});
    QCOMPARE(kept.frames[12].picks[0], -1L);
    QCOMPARE(kept.streams[1].missing, std::size_t{1});
  }

  void slowerStreamIsReused() {
    const std::int64_t p = 33'333'333;
    StreamStamps master{"/m", stream(60, p, 0, 2, 3), 0};
    StreamStamps pv{"/pv", stream(30, 2 * p, 3 * kMs, 2, 4), 0};
    const auto plan = synchronize(master, {pv}, false);
    QCOMPARE(plan.frames.size(), std::size_t{60});  // every frame finds its nearest PV image
    QCOMPARE(plan.streams[1].reused, std::size_t{30});
    QCOMPARE(plan.streams[1].unused, std::size_t{0});
    for (const auto& f : plan.frames) {
      // The pick is the nearest: no other PV stamp is closer.
      const auto t = master.stamps_ns[f.master];
      const auto d = std::llabs(pv.stamps_ns[static_cast<std::size_t>(f.picks[0])] - t);
      for (auto s : pv.stamps_ns) QVERIFY(std::llabs(s - t) >= d);
    }
    // A tolerance of 10 ms cannot reach the PV for about two thirds of the frames.
    pv.tolerance_ns = 10 * kMs;
    const auto tight = synchronize(master, {pv}, false);
    QVERIFY(tight.dropped > 25 && tight.dropped < 50);
  }

  void repeatedAndBackwardStamps() {
    std::vector<std::int64_t> s{0, 10, 20, 20, 30};
    QVERIFY(!firstBackwardStamp(s));
    const auto plan = synchronize({"/m", s, 0}, {}, false);
    QCOMPARE(plan.frames.size(), std::size_t{4});
    QCOMPARE(plan.streams[0].repeated_stamps, std::size_t{1});
    s[3] = 15;
    QCOMPARE(firstBackwardStamp(s).value_or(0), std::size_t{3});
  }

  void posesSlerpedToImageTimes() {
    // A rotation at constant rate about z and a linear drift: slerp and lerp are exact on it.
    std::vector<TimedPose> poses;
    for (int i = 0; i <= 60; ++i) {
      const double t = i / 60.0;
      poses.push_back({static_cast<std::int64_t>(t * 1e9), Eigen::Quaterniond(Eigen::AngleAxisd(1.2 * t, Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(0.3 * t, -0.1 * t, 0.5)});
    }
    poses[20].q.coeffs() *= -1;  // the same rotation with the other sign
    const PoseInterpolator interp(poses);
    for (double t : {0.0, 0.0123, 0.33, 0.5071, 0.999}) {
      const auto p = interp.at(static_cast<std::int64_t>(t * 1e9));
      QVERIFY(p);
      const Eigen::Quaterniond truth(Eigen::AngleAxisd(1.2 * t, Eigen::Vector3d::UnitZ()));
      QVERIFY(p->q.angularDistance(truth) < 1e-6);
      QVERIFY((p->t - Eigen::Vector3d(0.3 * t, -0.1 * t, 0.5)).norm() < 1e-9);
    }
    QVERIFY(!interp.at(static_cast<std::int64_t>(1.2e9)));  // past the end by more than half a period
    QVERIFY(!interp.at(static_cast<std::int64_t>(-0.2e9)));
    // A gap of half a second is not bridged.
    poses.erase(poses.begin() + 10, poses.begin() + 40);
    QVERIFY(!PoseInterpolator(poses).at(static_cast<std::int64_t>(0.4e9)));
  }

  void depthFromMillimetresAndMetres() {
    cv::Mat mm(4, 5, CV_16UC1);
    for (int i = 0; i < 20; ++i) mm.at<std::uint16_t>(i / 5, i % 5) = static_cast<std::uint16_t>(i == 7 ? 0 : 400 + 37 * i);
    QCOMPARE(cv::countNonZero(depthMillimetres(raw(mm, "16UC1"), "t") != mm), 0);
    // The same in metres as 32FC1, with NaN, negative and too-far values as "no depth".
    cv::Mat m;
    mm.convertTo(m, CV_32FC1, 1e-3);
    m.at<float>(1, 2) = std::numeric_limits<float>::quiet_NaN();
    m.at<float>(0, 0) = -1.0f;
    m.at<float>(3, 4) = 70.0f;
    cv::Mat expected = mm.clone();
    expected.at<std::uint16_t>(0, 0) = 0;
    expected.at<std::uint16_t>(3, 4) = 0;
    QCOMPARE(cv::countNonZero(depthMillimetres(raw(m, "32FC1"), "t") != expected), 0);
    // Big-endian 16UC1.
    cv::Mat be = mm.clone();
    for (int r = 0; r < be.rows; ++r)
      for (int c = 0; c < be.cols; ++c) be.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>((mm.at<std::uint16_t>(r, c) >> 8) | (mm.at<std::uint16_t>(r, c) << 8));
    BagImage b = raw(be, "16UC1");
    b.big_endian = true;
    QCOMPARE(cv::countNonZero(depthMillimetres(b, "t") != mm), 0);
  }

  void depthPngIsLosslessForAnyReader() {
    cv::Mat d(480, 640, CV_16UC1);
    cv::RNG rng(5);
    rng.fill(d, cv::RNG::UNIFORM, 0, 65536);
    d(cv::Rect(0, 0, 100, 100)).setTo(65535);
    const auto png = hocap::io::encodeDepthPng(d);
    const cv::Mat back = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    QCOMPARE(back.type(), CV_16UC1);
    QCOMPARE(cv::countNonZero(back != d), 0);
  }

  void colourEncodingsAndErrors() {
    cv::Mat bgr(8, 16, CV_8UC3, cv::Scalar(10, 120, 240));
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    QCOMPARE(cv::norm(colorImage(raw(rgb, "rgb8"), "t"), bgr, cv::NORM_INF), 0.0);
    // A compressed JPEG is passed through byte for byte.
    BagImage jpeg;
    jpeg.compressed = true;
    jpeg.format = "bgr8; jpeg compressed bgr8";
    cv::imencode(".jpg", bgr, jpeg.data);
    const auto out = colorJpeg(jpeg, "t");
    QVERIFY(std::equal(out.begin(), out.end(), jpeg.data.begin(), jpeg.data.end()));
    QCOMPARE(colorSize(jpeg, "t"), cv::Size(16, 8));
    // Errors name where the message was and what is wrong with it.
    auto message = [](auto&& f) {
      try {
        f();
      } catch (const BagError& e) {
        return QString(e.what());
      }
      return QString();
    };
    QVERIFY(message([&] { colorImage(raw(bgr, "bayer_rggb8"), "x.bag: topic /c at 1.000 s"); }).contains("x.bag: topic /c at 1.000 s: unknown colour encoding 'bayer_rggb8'"));
    BagImage shortData = raw(bgr, "bgr8");
    shortData.data.resize(100);
    QVERIFY(message([&] { colorImage(shortData, "w"); }).contains("100 bytes of pixels"));
    jpeg.data.resize(jpeg.data.size() / 2);
    QVERIFY(message([&] { colorJpeg(jpeg, "w"); }).contains("truncated"));
    QVERIFY(message([&] { depthMillimetres(raw(bgr, "bgr8"), "w"); }).contains("unknown depth encoding 'bgr8'"));
  }

  // Compressed images whose headers claim 40000 x 40000: refused from the header with the
  // message's place (OpenCV's decoder threw a cv::Exception out of the import before), and
  // never passed through into a recording whose readers would refuse them.
  void hugeCompressedImagesRefused() {
    BagImage jpeg;
    jpeg.compressed = true;
    jpeg.format = "jpeg";
    cv::imencode(".jpg", cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)), jpeg.data);
    for (std::size_t i = 2; i + 9 < jpeg.data.size(); ++i)
      if (jpeg.data[i] == 0xFF && jpeg.data[i + 1] == 0xC0) jpeg.data[i + 5] = jpeg.data[i + 7] = 0x9C, jpeg.data[i + 6] = jpeg.data[i + 8] = 0x40;
    auto message = [](auto&& f) {
      try {
        f();
      } catch (const BagError& e) {
        return QString(e.what());
      } catch (const std::exception& e) {
        return QString("NOT A BagError: ") + e.what();
      }
      return QString();
    };
    const char* where = "x.bag: topic /c at 1.000 s";
    for (const QString& m : {message([&] { colorImage(jpeg, where); }), message([&] { colorJpeg(jpeg, where); }),
                             message([&] { colorJpeg(jpeg, where, false); }), message([&] { colorSize(jpeg, where); })})
      QVERIFY2(m.startsWith(QString(where) + ": compressed image (jpeg) image of 40000x40000 is beyond"), qPrintable(m));
    // compressedDepth: a 12-byte header, then the PNG.
    BagImage depth;
    depth.compressed = true;
    depth.format = "16UC1; compressedDepth png";
    std::vector<uchar> png;
    cv::imencode(".png", cv::Mat(4, 4, CV_16UC1, cv::Scalar(700)), png);
    for (int k = 0; k < 4; ++k) png[static_cast<std::size_t>(16 + k)] = png[static_cast<std::size_t>(20 + k)] = static_cast<uchar>(40000u >> (24 - 8 * k));
    depth.data.assign(12, 0);
    depth.data.insert(depth.data.end(), png.begin(), png.end());
    const QString m = message([&] { depthMillimetres(depth, where); });
    QVERIFY2(m.contains("40000x40000 is beyond"), qPrintable(m));
  }
};

QTEST_GUILESS_MAIN(TestStreamSync)
#include "test_stream_sync.moc"
