// The prefetcher on the annotated fixture: every frame asked for becomes ready exactly once even
// when the look-ahead is longer than the sequence, layer changes in the middle of decoding
// still end in a complete frame, and a full-size feed is decoded at full size.
#include <QSignalSpy>
#include <QtTest>
#include <filesystem>

#include "frame_prefetcher.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace hocap;


class TestFramePrefetcher : public QObject {
  Q_OBJECT
 private slots:
  void initTestCase();
  void lookAheadLongerThanTheSequence();
  void layersChangedWhileDecoding();
  void enlargedFeedAtFullSize();

 private:
  std::shared_ptr<const review::ReviewData> data_;
};

void TestFramePrefetcher::initTestCase() {
  io::Problems problems;
  data_ = review::ReviewData::open(test::sequenceIn(fs::path(HOCAP_TEST_DATA) / "annotated_a"), {}, problems);
  QVERIFY(data_);
  QVERIFY(data_->numFrames() >= 10);
}

void TestFramePrefetcher::lookAheadLongerThanTheSequence() {
  views::FramePrefetcher p(data_, 2);
  p.setCapacity(data_->numFrames() + 30);
  QSignalSpy ready(&p, &views::FramePrefetcher::frameReady);
  p.request(data_->numFrames() - 3, 500, 1);  // wraps round the end onto every frame
  QVERIFY(QTest::qWaitFor([&] { return ready.count() >= data_->numFrames(); }, 60000));
  QTest::qWait(200);
  QCOMPARE(ready.count(), data_->numFrames());  // each frame once
  for (int f = 0; f < data_->numFrames(); ++f) {
    QVERIFY(p.isReady(f));
    const auto g = p.frame(f);
    QVERIFY(g);
    for (int v = 0; v < data_->numViews(); ++v) QVERIFY2(!g->images[static_cast<std::size_t>(v)].isNull(), qPrintable(g->errors[static_cast<std::size_t>(v)]));
  }
  QVERIFY(p.request(5, 500, -1));  // all there already
}

void TestFramePrefetcher::layersChangedWhileDecoding() {
  views::FramePrefetcher p(data_, 2);
  p.request(3, 12, 1);
  p.setLayers(review::kMasks);
  p.setLayers(review::kDepth | review::kKeypoints);
  QSignalSpy ready(&p, &views::FramePrefetcher::frameReady);
  p.request(3, 2, 1);
  QVERIFY(QTest::qWaitFor([&] { return p.isReady(3); }, 30000));
  const auto g = p.frame(3);
  for (int v = 0; v < data_->numViews(); ++v) QVERIFY(!g->images[static_cast<std::size_t>(v)].isNull());
  p.clear();
  QVERIFY(!p.isReady(3));
}

void TestFramePrefetcher::enlargedFeedAtFullSize() {
  views::FramePrefetcher p(data_, 2);
  QCOMPARE(p.reduce(0), 2);
  QCOMPARE(p.reduce(data_->numViews() - 1), 4);  // the HoloLens' 1280 px at a quarter
  p.setReduce(0, 1);
  p.request(0, 0, 1);
  QVERIFY(QTest::qWaitFor([&] { return p.isReady(0); }, 30000));
  QCOMPARE(p.frame(0)->images[0].width(), data_->camera(0).width);
  QCOMPARE(p.frame(0)->images[1].width(), data_->camera(1).width / 2);
}

QTEST_MAIN(TestFramePrefetcher)
#include "test_frame_prefetcher.moc"
