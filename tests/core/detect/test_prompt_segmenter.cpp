// PromptSegmenter on the first frame of the synthetic fixture (real renders with RealSense-like
// noise): the prompted view from its clicks, another view from the carried clicks, and a view
// that never had a prompt finding the object from what the others see; the masks are judged
// against the ground-truth masks the synthesiser rendered.
#include <QtTest>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "detect/prompt_segmenter.h"
#include "io/image_io.h"
#include "io/sequence.h"
#include "pipeline/segmentation_source.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;
using pipeline::pinhole;

namespace {

double iou(const cv::Mat& labels, const cv::Mat& truth, int value) {
  const cv::Mat a = labels == value, b = truth == value;
  const int u = cv::countNonZero(a | b);
  return u ? static_cast<double>(cv::countNonZero(a & b)) / u : 1.0;
}

}  // namespace

class TestPromptSegmenter : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void clickedViewCarriedViewAndReacquiredView();
  void clicksOnTheTableGiveNoMask();

 private:
  std::optional<io::Sequence> seq_;
  std::vector<std::vector<Eigen::Vector2d>> clicks_;  // per object, in its prompted view
  std::vector<int> prompted_;                         // per object
};

void TestPromptSegmenter::initTestCase() {
  const fs::path folder = test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "synth_a");
  seq_ = io::loadSequence(folder).sequence;
  QVERIFY(seq_);
  const auto prompts = nlohmann::json::parse(test::readText(folder / "processed/studio/prompts.json"));
  for (const auto& obj : seq_->objects) {
    const auto& p = prompts["objects"][obj.id][0];
    prompted_.push_back(-1);
    for (std::size_t v = 0; v < seq_->realsense.size(); ++v)
      if (seq_->realsense[v].serial == p["serial"].get<std::string>()) prompted_.back() = static_cast<int>(v);
    QVERIFY(prompted_.back() >= 0);
    clicks_.emplace_back();
    for (const auto& pt : p["points"]) clicks_.back().emplace_back(pt[0].get<double>(), pt[1].get<double>());
  }
  QCOMPARE(clicks_.size(), std::size_t{2});
}

void TestPromptSegmenter::clickedViewCarriedViewAndReacquiredView() {
  const int K = static_cast<int>(seq_->objects.size());
  const auto truthOf = [&](const io::Camera& c) {
    return cv::imread((seq_->folder / "ground_truth/masks" / c.serial / "mask_000000.png").string(), cv::IMREAD_UNCHANGED);
  };
  const auto frameOf = [&](const io::Camera& c) {
    return std::pair{io::readColorImage(seq_->colorPath(c.serial, 0)), io::readDepthImage(seq_->depthPath(c.serial, 0))};
  };
  int judged = 0;
  for (int k = 0; k < K; ++k) {
    // The prompted view, from this object's clicks only.
    const auto& clickedCam = seq_->realsense[static_cast<std::size_t>(prompted_[static_cast<std::size_t>(k)])];
    const auto [clickedBgr, clickedDepth] = frameOf(clickedCam);
    std::vector<std::vector<Eigen::Vector2d>> only(static_cast<std::size_t>(K));
    only[static_cast<std::size_t>(k)] = clicks_[static_cast<std::size_t>(k)];
    detect::PromptSegmenter clicked(pinhole(clickedCam), K);
    const double own = iou(clicked.start(clickedBgr, clickedDepth, only), truthOf(clickedCam), k + 1);
    qInfo("object %d, prompted view %s: IoU %.3f", k + 1, clickedCam.serial.c_str(), own);
    QVERIFY2(own > 0.8, qPrintable(QString::number(own)));
    // Every other view: from the carried clicks, and, with none, from the prompted view's points.
    for (const auto& cam : seq_->realsense) {
      if (cam.serial == clickedCam.serial) continue;
      const auto [bgr, depth] = frameOf(cam);
      const cv::Mat truth = truthOf(cam);
      std::vector<std::vector<Eigen::Vector2d>> carried(static_cast<std::size_t>(K));
      carried[static_cast<std::size_t>(k)] = detect::carryClicks(clicks_[static_cast<std::size_t>(k)], clickedDepth, pinhole(clickedCam), depth, pinhole(cam));
      if (cv::countNonZero(truth == k + 1) < 200 || carried[static_cast<std::size_t>(k)].size() < 2) continue;  // hidden here
      // Carried clicks land on the object here.
      const cv::Rect image(0, 0, truth.cols, truth.rows);
      for (const auto& c : carried[static_cast<std::size_t>(k)])
        QVERIFY2(cv::countNonZero(truth(cv::Rect(static_cast<int>(c.x()) - 2, static_cast<int>(c.y()) - 2, 5, 5) & image) == k + 1) > 0,
                 qPrintable(QString("%1: carried click (%2, %3) of object %4 misses it").arg(cam.serial.c_str()).arg(c.x()).arg(c.y()).arg(k + 1)));
      // The carried clicks, then the prompted view's mask carried too (as the segment stage does).
      detect::PromptSegmenter fromCarry(pinhole(cam), K);
      const double ic1 = iou(fromCarry.start(bgr, depth, carried), truth, k + 1);
      fromCarry.reacquire(k, clicked.objectPoints(k));
      const double ic = iou(fromCarry.labels(), truth, k + 1);
      QVERIFY2(ic1 > 0.5 && ic >= ic1, qPrintable(QString("%1: %2 then %3").arg(cam.serial.c_str()).arg(ic1).arg(ic)));
      // No prompt at all in this view: lost, then found from the prompted view's points.
      detect::PromptSegmenter blind(pinhole(cam), K);
      blind.start(bgr, depth, std::vector<std::vector<Eigen::Vector2d>>(static_cast<std::size_t>(K)));
      QVERIFY(blind.lost(k));
      QVERIFY(blind.reacquire(k, clicked.objectPoints(k)));
      QVERIFY(!blind.lost(k));
      const double ir = iou(blind.labels(), truth, k + 1);
      qInfo("object %d, %s: IoU %.3f from carried clicks, %.3f with the carried mask, %.3f re-acquired", k + 1, cam.serial.c_str(), ic1, ic, ir);
      // Prompted only later (the object appears late): the carried clicks start it afresh.
      detect::PromptSegmenter late(pinhole(cam), K);
      late.start(bgr, depth, std::vector<std::vector<Eigen::Vector2d>>(static_cast<std::size_t>(K)));
      QVERIFY(late.prompt(k, carried[static_cast<std::size_t>(k)]));
      const double il = iou(late.labels(), truth, k + 1);
      QVERIFY2(il > 0.5 && il > ic1 - 0.1, qPrintable(QString("%1: prompted late %2, at the start %3").arg(cam.serial.c_str()).arg(il).arg(ic1)));
      QVERIFY2(ic > 0.7 && ir > 0.7, qPrintable(QString("%1: %2 / %3").arg(cam.serial.c_str()).arg(ic).arg(ir)));
      ++judged;
    }
  }
  QVERIFY2(judged >= 8, qPrintable(QString::number(judged)));
}

void TestPromptSegmenter::clicksOnTheTableGiveNoMask() {
  // The table is not an object: seeds on it are dropped, and points of nothing seed nothing.
  const auto& cam = seq_->realsense[static_cast<std::size_t>(prompted_[0])];
  const cv::Mat depth = io::readDepthImage(seq_->depthPath(cam.serial, 0));
  const cv::Mat truth = cv::imread((seq_->folder / "ground_truth/masks" / cam.serial / "mask_000000.png").string(), cv::IMREAD_UNCHANGED);
  std::vector<cv::Point> table;
  cv::findNonZero((truth == 0) & (depth > 0), table);
  QVERIFY(!table.empty());
  const cv::Point t = table[table.size() / 2];
  detect::PromptSegmenter s(pinhole(cam), 1);
  const cv::Mat labels = s.start(io::readColorImage(seq_->colorPath(cam.serial, 0)), depth, {{Eigen::Vector2d(t.x, t.y)}});
  QVERIFY2(cv::countNonZero(labels) < 50, qPrintable(QString::number(cv::countNonZero(labels))));
  QVERIFY(s.lost(0));
  QVERIFY(!s.reacquire(0, {}));
}

QTEST_GUILESS_MAIN(TestPromptSegmenter)
#include "test_prompt_segmenter.moc"
