// The timeline strip: clicks and buttons ask for the right frame, "Next worst" finds the bad
// stretches, 10,000 frames x 20 tracks repaint fast (the strips are cached images), and the
// painted strips are red where the frames are bad.
#include <QtTest>
#include <QElapsedTimer>
#include <QLabel>
#include <QScrollBar>
#include <QSpinBox>
#include <QToolButton>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.h"
#include "timeline.h"

using namespace hocap;
namespace fs = std::filesystem;

class TestTimeline : public QObject {
  Q_OBJECT
 private slots:
  void clickAtFrameAsksForIt();
  void dragAsksForEachFrame();
  void buttonsStepAndClamp();
  void spinBoxAndPlayButton();
  void nextWorstGoesToTheWorstFrames();
  void toolTipNamesTrackFrameAndValue();
  void manyRowsScroll();
  void longFileRepaintsFastAndShowsRed();
  void dragAcrossStripsSelectsARange();
  void clickEscAndButtonClearTheRange();
  void comparisonShowsBeforeUnderEachTrack();
};

namespace {

// Frames 0..n-1 with a small deterministic wiggle around `base`, `badValue` on [badBegin, badEnd).
review::QualityTrack generatedTrack(const std::string& metric, const std::string& unit, int n, float base, float wiggle,
                                    float badValue, int badBegin, int badEnd) {
  review::QualityTrack t;
  t.stage = "object-track";
  t.subject = "G01_1";
  t.metric = metric;
  t.unit = unit;
  for (int f = 0; f < n; ++f) {
    const float noise = wiggle * static_cast<float>((f * 7919) % 101) / 100.f;
    t.values.push_back(f >= badBegin && f < badEnd ? badValue : base + noise);
  }
  review::fitBadnessAnchors(t);
  return t;
}

review::QualityTracks threeTracks(int n) {
  review::QualityTracks q;
  q.num_frames = n;
  q.tracks.push_back(generatedTrack("rms_sdf", "mm", n, 1.5f, 0.2f, 12.f, n / 2, n / 2 + 5));
  q.tracks.push_back(generatedTrack("inlier_fraction", "ratio", n, 0.97f, 0.02f, 0.3f, 10, 12));
  q.tracks.push_back(generatedTrack("points", "count", n, 4000, 300, 4000, 0, 0));
  return q;
}

// The x (in the strip area) of the middle of frame k.
int xOfFrame(const views::Timeline& t, int k) {
  const QRect r = t.framesRect();
  return r.left() + static_cast<int>((k + 0.5) * r.width() / t.numFrames());
}

// The y of the middle of track row `row`, found through the hover text that names the track.
int yOfRow(const views::Timeline& t, int row) {
  const auto& track = t.tracks().tracks[static_cast<std::size_t>(row)];
  const QString label = QString::fromStdString(track.stage + " \u00b7 " + track.subject + " \u00b7 " + track.metric);
  const int x = xOfFrame(t, 0);
  int first = -1, last = -1;
  for (int y = 0; y < t.stripArea()->height(); ++y)
    if (t.toolTipAt({x, y}).startsWith(label)) {
      if (first < 0) first = y;
      last = y;
    }
  return first < 0 ? -1 : (first + last) / 2;
}

void show(views::Timeline& t, QSize size) {
  t.resize(size);
  t.show();
  QVERIFY(QTest::qWaitForWindowExposed(&t));
}

void sendMouse(QWidget* w, QEvent::Type type, QPoint pos, Qt::MouseButtons buttons) {
  QMouseEvent e(type, QPointF(pos), w->mapToGlobal(QPointF(pos)), Qt::LeftButton, buttons, Qt::NoModifier);
  QCoreApplication::sendEvent(w, &e);
}

// Mean time of a repaint (cursor moved each time, as in playback), the best of three batches so
// a moment of load on the machine does not decide.
double meanRepaintMs(views::Timeline& t, int repaints) {
  double best = 1e9;
  for (int batch = 0; batch < 3; ++batch) {
    QElapsedTimer timer;
    timer.start();
    for (int i = 0; i < repaints; ++i) {
      t.setFrame((i * 197) % t.numFrames());
      t.repaint();
    }
    best = std::min(best, static_cast<double>(timer.nsecsElapsed()) / 1e6 / repaints);
  }
  return best;
}

bool isRed(QRgb c) { return qRed(c) > 180 && qGreen(c) < 100 && qBlue(c) < 100; }
bool isGreen(QRgb c) { return qGreen(c) > 130 && qGreen(c) > qRed(c) + 25 && qGreen(c) > qBlue(c) + 40; }
bool isGrey(QRgb c) { return std::abs(qRed(c) - qGreen(c)) < 12 && std::abs(qGreen(c) - qBlue(c)) < 12 && qRed(c) > 120; }

}  // namespace

void TestTimeline::clickAtFrameAsksForIt() {
  views::Timeline t;
  t.setNumFrames(200);
  t.setTracks(threeTracks(200));
  show(t, {1000, 260});
  QCOMPARE(t.trackRowCount(), 3);
  QSignalSpy spy(&t, &views::Timeline::frameRequested);
  const int rowY = yOfRow(t, 1);
  QVERIFY(rowY > 0);
  for (const int k : {0, 17, 100, 150, 199}) {
    QTest::mouseClick(t.stripArea(), Qt::LeftButton, {}, QPoint(xOfFrame(t, k), rowY));
    QVERIFY(!spy.isEmpty());
    QCOMPARE(spy.last().at(0).toInt(), k);
  }
  // The ruler scrubs too.
  QTest::mouseClick(t.stripArea(), Qt::LeftButton, {}, QPoint(xOfFrame(t, 42), 4));
  QCOMPARE(spy.last().at(0).toInt(), 42);
  // The label column does not.
  const auto before = spy.count();
  QTest::mouseClick(t.stripArea(), Qt::LeftButton, {}, QPoint(5, rowY));
  QCOMPARE(spy.count(), before);
  // The cursor moves only when the app says so.
  QCOMPARE(t.frame(), 0);
}

void TestTimeline::dragAsksForEachFrame() {
  views::Timeline t;
  t.setNumFrames(100);
  t.setTracks(threeTracks(100));
  show(t, {1000, 260});
  QSignalSpy spy(&t, &views::Timeline::frameRequested);
  const int y = yOfRow(t, 0);
  sendMouse(t.stripArea(), QEvent::MouseButtonPress, {xOfFrame(t, 10), y}, Qt::LeftButton);
  for (int k = 11; k <= 30; ++k) sendMouse(t.stripArea(), QEvent::MouseMove, {xOfFrame(t, k), y}, Qt::LeftButton);
  // Past the right end: clamped to the last frame.
  sendMouse(t.stripArea(), QEvent::MouseMove, {t.stripArea()->width() + 50, y}, Qt::LeftButton);
  sendMouse(t.stripArea(), QEvent::MouseButtonRelease, {t.stripArea()->width() + 50, y}, Qt::NoButton);
  QCOMPARE(spy.count(), 22);
  QCOMPARE(spy.first().at(0).toInt(), 10);
  QCOMPARE(spy.at(20).at(0).toInt(), 30);
  QCOMPARE(spy.last().at(0).toInt(), 99);
  // Moving without the button pressed asks for nothing.
  sendMouse(t.stripArea(), QEvent::MouseMove, {xOfFrame(t, 50), y}, Qt::NoButton);
  QCOMPARE(spy.count(), 22);
}

void TestTimeline::buttonsStepAndClamp() {
  views::Timeline t;
  t.setNumFrames(100);
  show(t, {900, 200});
  QSignalSpy spy(&t, &views::Timeline::frameRequested);
  t.setFrame(50);
  QCOMPARE(t.frame(), 50);
  QCOMPARE(spy.count(), 0);  // setFrame only moves the cursor
  const auto press = [&](const char* name) {
    auto* b = t.findChild<QToolButton*>(QString::fromLatin1(name));
    if (!b) qFatal("no button %s", name);
    QTest::mouseClick(b, Qt::LeftButton);
    return spy.isEmpty() ? -1000 : spy.last().at(0).toInt();
  };
  QCOMPARE(press("step+1"), 51);
  QCOMPARE(press("step-1"), 49);
  QCOMPARE(press("step+10"), 60);
  QCOMPARE(press("step-10"), 40);
  QCOMPARE(press("home"), 0);
  QCOMPARE(press("end"), 99);
  t.setFrame(95);
  QCOMPARE(press("step+10"), 99);
  t.setFrame(3);
  QCOMPARE(press("step-10"), 0);
  t.stepBy(2);
  QCOMPARE(spy.last().at(0).toInt(), 5);
  t.setFrame(1000);  // clamped
  QCOMPARE(t.frame(), 99);
}

void TestTimeline::spinBoxAndPlayButton() {
  views::Timeline t;
  t.setNumFrames(300);
  show(t, {900, 200});
  QSignalSpy frames(&t, &views::Timeline::frameRequested);
  QSignalSpy play(&t, &views::Timeline::playToggled);
  auto* spin = t.findChild<QSpinBox*>(QStringLiteral("frame"));
  QVERIFY(spin);
  QCOMPARE(spin->maximum(), 299);
  QVERIFY(spin->suffix().contains(QStringLiteral("300")));
  t.setFrame(120);
  QCOMPARE(spin->value(), 120);
  QCOMPARE(frames.count(), 0);
  spin->setValue(200);
  QCOMPARE(frames.count(), 1);
  QCOMPARE(frames.last().at(0).toInt(), 200);

  auto* playButton = t.findChild<QToolButton*>(QStringLiteral("play"));
  QVERIFY(playButton);
  QTest::mouseClick(playButton, Qt::LeftButton);
  QCOMPARE(play.count(), 1);
  QCOMPARE(play.last().at(0).toBool(), true);
  QVERIFY(t.isPlaying());
  t.setPlaying(false);  // the app stopped at the end: no signal back
  QCOMPARE(play.count(), 1);
  QVERIFY(!t.isPlaying());
  QVERIFY(!playButton->isChecked());
  QCOMPARE(playButton->focusPolicy(), Qt::NoFocus);
}

void TestTimeline::nextWorstGoesToTheWorstFrames() {
  views::Timeline t;
  review::QualityTracks q;
  q.num_frames = 500;
  auto worst = generatedTrack("rms_sdf", "mm", 500, 1.5f, 0.2f, 8.f, 300, 311);
  worst.values[305] = 20.f;  // the worst frame
  q.tracks.push_back(worst);
  auto milder = generatedTrack("inlier_fraction", "ratio", 500, 0.97f, 0.02f, 0.5f, 100, 104);
  milder.values[101] = 0.4f;
  q.tracks.push_back(milder);
  t.setNumFrames(500);
  t.setTracks(q);
  show(t, {1000, 260});
  // The app's part: show the frame asked for.
  connect(&t, &views::Timeline::frameRequested, &t, &views::Timeline::setFrame);
  QSignalSpy spy(&t, &views::Timeline::frameRequested);
  auto* button = t.findChild<QToolButton*>(QStringLiteral("nextWorst"));
  QVERIFY(button && button->isEnabled() && !button->toolTip().isEmpty());
  QTest::mouseClick(button, Qt::LeftButton);
  QCOMPARE(spy.last().at(0).toInt(), 305);
  QCOMPARE(t.frame(), 305);
  QTest::mouseClick(button, Qt::LeftButton);
  const int second = spy.last().at(0).toInt();
  QVERIFY2(second >= 100 && second < 104, qPrintable(QString::number(second)));
  // Elsewhere (the reviewer scrubbed away): the worst again.
  t.setFrame(450);
  t.jumpToNextWorst();
  QCOMPARE(spy.last().at(0).toInt(), 305);
  // Without any value there is nowhere to go.
  views::Timeline empty;
  empty.setNumFrames(50);
  QSignalSpy none(&empty, &views::Timeline::frameRequested);
  empty.jumpToNextWorst();
  QCOMPARE(none.count(), 0);
  QVERIFY(!empty.findChild<QToolButton*>(QStringLiteral("nextWorst"))->isEnabled());
}

void TestTimeline::toolTipNamesTrackFrameAndValue() {
  views::Timeline t;
  auto q = threeTracks(200);
  q.tracks[0].values[17] = 2.25f;
  q.tracks[0].values[18] = std::nullopt;
  t.setTracks(q);  // the number of frames comes from the tracks
  QCOMPARE(t.numFrames(), 200);
  show(t, {1000, 260});
  const int y = yOfRow(t, 0);
  QVERIFY(y > 0);
  const QString text = t.toolTipAt({xOfFrame(t, 17), y});
  QVERIFY2(text.contains(QStringLiteral("rms_sdf")) && text.contains(QStringLiteral("frame 17")) &&
               text.contains(QStringLiteral("2.25 mm")),
           qPrintable(text));
  QVERIFY(t.toolTipAt({xOfFrame(t, 18), y}).contains(QStringLiteral("no value")));
  QVERIFY(t.toolTipAt({5, y}).contains(QStringLiteral("lower is better")));
  QVERIFY(t.toolTipAt({xOfFrame(t, 17), 2}).isEmpty());  // the ruler
}

void TestTimeline::manyRowsScroll() {
  views::Timeline t;
  review::QualityTracks q;
  q.num_frames = 300;
  for (int i = 0; i < 20; ++i) {
    auto track = generatedTrack("rms_sdf", "mm", 300, 1.5f, 0.2f, 12.f, 10 * i, 10 * i + 3);
    track.subject = "G" + std::to_string(10 + i) + "_1";
    q.tracks.push_back(track);
  }
  t.setTracks(q);
  show(t, {1000, 170});
  QCOMPARE(t.trackRowCount(), 20);
  auto* scroll = t.findChild<QScrollBar*>();
  QVERIFY(scroll && scroll->isVisible());
  QVERIFY(yOfRow(t, 0) > 0);
  QCOMPARE(yOfRow(t, 19), -1);  // below the visible rows
  // The wheel over the strips scrolls the rows (it does not change the frame).
  QSignalSpy frames(&t, &views::Timeline::frameRequested);
  const QPoint at(xOfFrame(t, 100), yOfRow(t, 0));
  for (int i = 0; i < 20; ++i) {
    QWheelEvent wheel(QPointF(at), QPointF(t.stripArea()->mapToGlobal(at)), {}, {0, -120}, Qt::NoButton, Qt::NoModifier,
                      Qt::NoScrollPhase, false);
    QCoreApplication::sendEvent(t.stripArea(), &wheel);
  }
  QCOMPARE(frames.count(), 0);
  QCOMPARE(scroll->value(), scroll->maximum());
  QVERIFY(yOfRow(t, 19) > 0);
  QCOMPARE(yOfRow(t, 0), -1);
}

void TestTimeline::longFileRepaintsFastAndShowsRed() {
  constexpr int kFrames = 10000;
  constexpr int kBadBegin = 3000, kBadEnd = 3100, kNullBegin = 6000, kNullEnd = 6200;
  test::TempDir dir("timeline_long");
  // Four stages' files, five tracks each: 20 tracks of 10,000 frames.
  const std::vector<std::pair<std::string, std::string>> stages{
      {"segment", "segmentation"}, {"object-track", "object_pose_solver"}, {"hand-fit", "hand_pose_solver"}, {"joint", "joint"}};
  struct Metric {
    std::string subject, name, unit;
    double base, wiggle, bad;
  };
  const std::vector<Metric> metrics{{"G01_1", "rms_sdf", "mm", 1.5, 0.3, 25},
                                    {"G01_1", "inlier_fraction", "ratio", 0.97, 0.02, 0.2},
                                    {"G01_1", "points", "count", 4000, 400, 200},
                                    {"right", "joint_error", "mm", 4, 1, 60},
                                    {"right", "surface_rms", "mm", 2, 0.4, 30}};
  for (const auto& [stage, folder] : stages) {
    nlohmann::json j{{"stage", stage}, {"num_frames", kFrames}, {"tracks", nlohmann::json::object()}, {"units", nlohmann::json::object()}};
    for (const auto& m : metrics) {
      nlohmann::json values = nlohmann::json::array();
      for (int f = 0; f < kFrames; ++f) {
        if (f >= kNullBegin && f < kNullEnd)
          values.push_back(nullptr);
        else if (f >= kBadBegin && f < kBadEnd)
          values.push_back(m.bad);
        else
          values.push_back(m.base + m.wiggle * ((f * 7919) % 101) / 100.0);
      }
      j["tracks"][m.subject][m.name] = values;
      j["units"][m.name] = m.unit;
    }
    fs::create_directories(dir.path() / "processed" / folder);
    std::ofstream(dir.path() / "processed" / folder / "quality.json") << j.dump();
  }
  const auto tracks = review::readQualityTracks(dir.path(), kFrames);
  QVERIFY(tracks.problems.empty());
  QCOMPARE(tracks.tracks.size(), std::size_t(20));

  views::Timeline t;
  t.setNumFrames(kFrames);
  show(t, {1600, 420});
  QElapsedTimer timer;
  timer.start();
  t.setTracks(tracks);
  const double setTracksMs = static_cast<double>(timer.nsecsElapsed()) / 1e6;
  QCOMPARE(t.trackRowCount(), 20);
  QCoreApplication::processEvents();
  constexpr int kRepaints = 50;
  const double meanMs = meanRepaintMs(t, kRepaints);

  // The same 20 rows over 500 frames: painting that loops over frames costs ~20x less there,
  // painting cached images the same. (At 10,000 frames a per-frame fillRect loop measured
  // ~19 ms a repaint here against ~1.2 ms for the cached images.)
  review::QualityTracks shortTracks = tracks;
  shortTracks.num_frames = 500;
  for (auto& track : shortTracks.tracks) track.values.resize(500);
  views::Timeline shortTimeline;
  shortTimeline.setNumFrames(500);
  shortTimeline.setTracks(shortTracks);
  show(shortTimeline, {1600, 420});
  const double shortMeanMs = meanRepaintMs(shortTimeline, kRepaints);
  qInfo("20 tracks: setTracks %.1f ms at 10,000 frames; mean repaint %.2f ms at 10,000 frames, %.2f ms at 500 "
        "frames (%d repaints each)",
        setTracksMs, meanMs, shortMeanMs, kRepaints);
  QVERIFY2(meanMs < 50, qPrintable(QStringLiteral("mean repaint %1 ms").arg(meanMs)));
  QVERIFY2(meanMs < 2.5 * shortMeanMs + 0.5,
           qPrintable(QStringLiteral("repaint grows with the frame count: %1 ms at 10,000 frames, %2 ms at 500")
                          .arg(meanMs)
                          .arg(shortMeanMs)));

  // Painted: red over the bad frames, green over good ones, grey where there is no value.
  t.setFrame(kFrames - 1);
  const QImage image = t.grab().toImage();
  if (const QString snapshot = qEnvironmentVariable("HOCAP_TIMELINE_SNAPSHOT"); !snapshot.isEmpty()) image.save(snapshot);
  const QPoint origin = t.stripArea()->mapTo(&t, QPoint(0, 0));
  int redRows = 0, greenRows = 0, greyRows = 0;
  for (int row = 0; row < t.trackRowCount(); ++row) {
    const int y = yOfRow(t, row);
    if (y < 0) continue;  // scrolled out of view
    const auto at = [&](int frame) { return image.pixel(origin + QPoint(xOfFrame(t, frame), y)); };
    redRows += isRed(at((kBadBegin + kBadEnd) / 2));
    greenRows += isGreen(at(1500)) || isGreen(at(8001));
    greyRows += isGrey(at((kNullBegin + kNullEnd) / 2));
  }
  qInfo("visible rows: %d red at the bad stretch, %d green elsewhere, %d grey at no value", redRows, greenRows, greyRows);
  QVERIFY(redRows >= 15);
  QVERIFY(greenRows >= 15);
  QVERIFY(greyRows >= 15);
  QSet<QRgb> colours;
  for (int y = 0; y < image.height(); y += 3)
    for (int x = 0; x < image.width(); x += 7) colours.insert(image.pixel(x, y));
  QVERIFY(colours.size() > 20);
}

namespace {

// The first and last y of track row `row` (its strip and, while comparing, the "before" strip).
std::pair<int, int> rowSpan(const views::Timeline& t, int row) {
  const auto& track = t.tracks().tracks[static_cast<std::size_t>(row)];
  const QString label = QString::fromStdString(track.stage + " \u00b7 " + track.subject + " \u00b7 " + track.metric);
  int first = -1, last = -1;
  for (int y = 0; y < t.stripArea()->height(); ++y)
    if (t.toolTipAt({xOfFrame(t, 0), y}).startsWith(label)) {
      if (first < 0) first = y;
      last = y;
    }
  return {first, last};
}

void saveScreenshot(QWidget& w, const QString& name) {
  if (const QString dir = qEnvironmentVariable("HOCAP_SCREENSHOT_DIR"); !dir.isEmpty()) w.grab().save(dir + "/" + name);
}

}  // namespace

void TestTimeline::dragAcrossStripsSelectsARange() {
  views::Timeline t;
  t.setTracks(threeTracks(100));
  show(t, {1000, 260});
  QSignalSpy selected(&t, &views::Timeline::rangeSelected);
  QSignalSpy frames(&t, &views::Timeline::frameRequested);
  const int y = yOfRow(t, 1);
  sendMouse(t.stripArea(), QEvent::MouseButtonPress, {xOfFrame(t, 20), y}, Qt::LeftButton);
  for (int k = 21; k <= 40; ++k) sendMouse(t.stripArea(), QEvent::MouseMove, {xOfFrame(t, k), y}, Qt::LeftButton);
  QCOMPARE(selected.count(), 0);  // only when the drag ends
  QVERIFY(t.hasRange());          // but the band follows the drag
  sendMouse(t.stripArea(), QEvent::MouseButtonRelease, {xOfFrame(t, 40), y}, Qt::NoButton);
  QCOMPARE(selected.count(), 1);
  QCOMPARE(selected.last().at(0).toInt(), 20);
  QCOMPARE(selected.last().at(1).toInt(), 41);  // half-open: frames 20..40
  QCOMPARE(t.rangeBegin(), 20);
  QCOMPARE(t.rangeEnd(), 41);
  QCOMPARE(frames.last().at(0).toInt(), 40);  // the cursor followed the drag's end
  auto* label = t.findChild<QLabel*>(QStringLiteral("range"));
  QVERIFY(label && label->isVisible() && label->text().contains(QStringLiteral("20:41")));

  // Painted: a blue band over the range, not outside it (all three rows are green there).
  QCoreApplication::processEvents();
  const QImage image = t.stripArea()->grab().toImage();
  const QRgb inside = image.pixel(xOfFrame(t, 30), yOfRow(t, 2)), outside = image.pixel(xOfFrame(t, 70), yOfRow(t, 2));
  QVERIFY2(qBlue(inside) > qBlue(outside) + 15, qPrintable(QString("%1 vs %2").arg(qBlue(inside)).arg(qBlue(outside))));
  t.setFrame(40);
  saveScreenshot(t, QStringLiteral("timeline_selection.png"));

  // Right to left selects the same way.
  sendMouse(t.stripArea(), QEvent::MouseButtonPress, {xOfFrame(t, 60), y}, Qt::LeftButton);
  sendMouse(t.stripArea(), QEvent::MouseMove, {xOfFrame(t, 55), y}, Qt::LeftButton);
  sendMouse(t.stripArea(), QEvent::MouseButtonRelease, {xOfFrame(t, 55), y}, Qt::NoButton);
  QCOMPARE(selected.last().at(0).toInt(), 55);
  QCOMPARE(selected.last().at(1).toInt(), 61);

  // A drag on the ruler scrubs only.
  const auto before = selected.count();
  sendMouse(t.stripArea(), QEvent::MouseButtonPress, {xOfFrame(t, 5), 4}, Qt::LeftButton);
  sendMouse(t.stripArea(), QEvent::MouseMove, {xOfFrame(t, 15), 4}, Qt::LeftButton);
  sendMouse(t.stripArea(), QEvent::MouseButtonRelease, {xOfFrame(t, 15), 4}, Qt::NoButton);
  QCOMPARE(selected.count(), before);
  QCOMPARE(frames.last().at(0).toInt(), 15);
  QCOMPARE(t.rangeBegin(), 55);

  // The app may set a range itself (no signal back).
  t.setRange(10, 500);
  QCOMPARE(t.rangeEnd(), 100);  // clamped to the recording
  QCOMPARE(selected.count(), before);
}

void TestTimeline::clickEscAndButtonClearTheRange() {
  views::Timeline t;
  t.setTracks(threeTracks(100));
  show(t, {1000, 260});
  QSignalSpy cleared(&t, &views::Timeline::rangeCleared);
  QSignalSpy frames(&t, &views::Timeline::frameRequested);
  const int y = yOfRow(t, 0);
  const auto select = [&] {
    sendMouse(t.stripArea(), QEvent::MouseButtonPress, {xOfFrame(t, 30), y}, Qt::LeftButton);
    sendMouse(t.stripArea(), QEvent::MouseMove, {xOfFrame(t, 35), y}, Qt::LeftButton);
    sendMouse(t.stripArea(), QEvent::MouseButtonRelease, {xOfFrame(t, 35), y}, Qt::NoButton);
    return t.hasRange();
  };
  QVERIFY(select());
  // A plain click clears it and still moves the cursor.
  QTest::mouseClick(t.stripArea(), Qt::LeftButton, {}, QPoint(xOfFrame(t, 70), y));
  QVERIFY(!t.hasRange());
  QCOMPARE(cleared.count(), 1);
  QCOMPARE(frames.last().at(0).toInt(), 70);
  // Esc.
  QVERIFY(select());
  QTest::keyClick(t.stripArea(), Qt::Key_Escape);
  QVERIFY(!t.hasRange());
  QCOMPARE(cleared.count(), 2);
  // Esc without a range is not taken (the main window may use it).
  QKeyEvent esc(QEvent::KeyPress, Qt::Key_Escape, Qt::NoModifier);
  QCoreApplication::sendEvent(t.stripArea(), &esc);
  QVERIFY(!esc.isAccepted());
  QCOMPARE(cleared.count(), 2);
  // The clear button beside the range's label.
  QVERIFY(select());
  auto* button = t.findChild<QToolButton*>(QStringLiteral("clearRange"));
  QVERIFY(button && button->isVisible());
  QTest::mouseClick(button, Qt::LeftButton);
  QVERIFY(!t.hasRange());
  QCOMPARE(cleared.count(), 3);
  QVERIFY(!button->isVisible());
}

void TestTimeline::comparisonShowsBeforeUnderEachTrack() {
  // Before a range re-run, frames 40..49 of the first track were bad; after it, good.
  const int n = 100;
  review::QualityTracks before = threeTracks(n);
  before.tracks[0] = generatedTrack("rms_sdf", "mm", n, 1.5f, 0.2f, 12.f, 40, 50);
  review::QualityTracks after = threeTracks(n);
  after.tracks[0] = generatedTrack("rms_sdf", "mm", n, 1.5f, 0.2f, 12.f, 0, 0);
  after.tracks[0].values[45] = 1.55f;
  views::Timeline t;
  t.setTracks(after);
  show(t, {1000, 300});
  const auto [plainFirst, plainLast] = rowSpan(t, 0);
  t.setComparison(before);
  QVERIFY(t.hasComparison());
  t.setRange(40, 50);
  QCoreApplication::processEvents();
  const auto [first, last] = rowSpan(t, 0);
  QVERIFY2(last - first > plainLast - plainFirst + 3, "rows grow to hold the before strip");
  const QString tip = t.toolTipAt({xOfFrame(t, 45), first + 2});
  QVERIFY2(tip.contains(QStringLiteral("1.55 mm")) && tip.contains(QStringLiteral("before: 12 mm")), qPrintable(tip));

  const QImage image = t.stripArea()->grab().toImage();
  saveScreenshot(t, QStringLiteral("timeline_comparison.png"));
  const auto at = [&](int frame, int y) { return image.pixel(xOfFrame(t, frame), y); };
  const int mainY = first + 5, beforeY = last - 2;
  // Now: green over the re-run frames (under the selection's light tint) and elsewhere.
  QVERIFY(isGreen(at(20, mainY)));
  QVERIFY2(qGreen(at(45, mainY)) > qRed(at(45, mainY)), "re-run frames are good now");
  // Before: red where they were bad, green elsewhere.
  QVERIFY2(qRed(at(45, beforeY)) > qGreen(at(45, beforeY)) + 60, qPrintable(QString::number(at(45, beforeY), 16)));
  QVERIFY(isGreen(at(20, beforeY)));

  t.clearComparison();
  QVERIFY(!t.hasComparison());
  const auto [againFirst, againLast] = rowSpan(t, 0);
  QCOMPARE(againLast - againFirst, plainLast - plainFirst);
  QVERIFY(!t.toolTipAt({xOfFrame(t, 45), againFirst + 2}).contains(QStringLiteral("before")));
}

QTEST_MAIN(TestTimeline)
#include "test_timeline.moc"
