// Left and right exchanged over a stretch is found there, for both tracks; hands moving fast
// or passing close to each other are not a swap; a recording swapped from its start to a frame
// is found too (the shorter labelling is the swapped one).
#include <QtTest>
#include <cmath>

#include "qa/hand_swap.h"

using namespace hocap;

namespace {

using Wrists = std::array<std::vector<std::optional<Eigen::Vector3d>>, 2>;

// Two hands 30 cm apart, each circling by 2 cm with its own phase.
Wrists twoHands(int n, double speed = 0.1) {
  Wrists w;
  for (int f = 0; f < n; ++f) {
    w[0].push_back(Eigen::Vector3d(0.15 + 0.02 * std::cos(speed * f), 0.02 * std::sin(speed * f), 0.1));
    w[1].push_back(Eigen::Vector3d(-0.15 + 0.02 * std::sin(speed * f), 0.02 * std::cos(speed * f), 0.1));
  }
  return w;
}

void swapOver(Wrists& w, int a, int b) {
  for (int f = a; f < b; ++f) std::swap(w[0][static_cast<std::size_t>(f)], w[1][static_cast<std::size_t>(f)]);
}

}  // namespace

class TestHandSwap : public QObject {
  Q_OBJECT
 private slots:
  void aSwappedStretchIsFound() {
    auto w = twoHands(60);
    swapOver(w, 40, 50);
    const auto found = qa::handSwaps(w);
    QCOMPARE(found.size(), std::size_t{2});
    for (const auto& f : found) {
      QCOMPARE(f.kind, std::string(qa::kind::kHandSwap));
      QCOMPARE(f.frames, (pipeline::FrameRange{40, 50}));
      QVERIFY(f.score >= 12);
    }
    QCOMPARE(found[0].track, std::string("right"));
    QCOMPARE(found[1].track, std::string("left"));
  }
  void aSwapFromTheStartIsFound() {
    auto w = twoHands(60);
    swapOver(w, 0, 12);
    const auto found = qa::handSwaps(w);
    QCOMPARE(found.size(), std::size_t{2});
    QCOMPARE(found[0].frames, (pipeline::FrameRange{0, 12}));
  }
  void fastOrCloseHandsAreNoSwap() {
    QVERIFY(qa::handSwaps(twoHands(90, 2.0)).empty());  // 34 mm per frame each, far from the other
    // Hands passing 2 cm from each other: trading places explains nothing better.
    Wrists w;
    for (int f = 0; f < 60; ++f) {
      w[0].push_back(Eigen::Vector3d(0.3 - 0.01 * f, 0.01, 0.1));
      w[1].push_back(Eigen::Vector3d(-0.3 + 0.01 * f, -0.01, 0.1));
    }
    QVERIFY(qa::handSwaps(w).empty());
  }
  void aMissingHandIsNoSwap() {
    auto w = twoHands(60);
    for (int f = 20; f < 30; ++f) w[1][static_cast<std::size_t>(f)].reset();
    QVERIFY(qa::handSwaps(w).empty());
    w[0].clear();
    QVERIFY(qa::handSwaps(w).empty());
  }
};

QTEST_APPLESS_MAIN(TestHandSwap)
#include "test_hand_swap.moc"
