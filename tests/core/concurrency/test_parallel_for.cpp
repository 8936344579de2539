// The one thread helper of core/: every item done once, whatever the thread count; the slot a
// thread keeps; the first exception carried out after all threads stop, with no item started
// after it; a cancel stopping the hand-out; and JobQueue's bounded queue with the same policy.
#include <QtTest>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "concurrency/job_queue.h"
#include "concurrency/parallel_for.h"

using namespace hocap;

class TestParallelFor : public QObject {
  Q_OBJECT
 private slots:
  void everyItemOnce_data();
  void everyItemOnce();
  void slotsAreThreadsOwn();
  void firstErrorIsRethrownAndStopsTheHandOut();
  void cancelStopsTheHandOut();
  void jobQueueRunsAllAndKeepsTheFirstError();
};

void TestParallelFor::everyItemOnce_data() {
  QTest::addColumn<int>("n");
  QTest::addColumn<int>("threads");
  QTest::newRow("none") << 0 << 4;
  QTest::newRow("one thread") << 100 << 1;
  QTest::newRow("more threads than items") << 3 << 8;
  QTest::newRow("many") << 1000 << 4;
  QTest::newRow("zero threads means one") << 10 << 0;
}

void TestParallelFor::everyItemOnce() {
  QFETCH(int, n);
  QFETCH(int, threads);
  std::vector<std::atomic<int>> done(static_cast<std::size_t>(n));
  concurrency::parallelFor(n, threads, [&](int i) { ++done[static_cast<std::size_t>(i)]; });
  for (int i = 0; i < n; ++i) QCOMPARE(done[static_cast<std::size_t>(i)].load(), 1);
}

void TestParallelFor::slotsAreThreadsOwn() {
  const int n = 400, threads = 3;
  QCOMPARE(concurrency::slotsFor(n, threads), threads);
  QCOMPARE(concurrency::slotsFor(2, threads), 2);
  std::vector<std::thread::id> owner(static_cast<std::size_t>(threads));
  std::vector<int> perSlot(static_cast<std::size_t>(threads), 0);  // no lock: a slot is one thread's
  std::mutex m;
  bool shared = false;
  concurrency::parallelFor(n, threads, [&](int, int slot) {
    QVERIFY(slot >= 0 && slot < threads);
    ++perSlot[static_cast<std::size_t>(slot)];
    std::lock_guard lock(m);
    auto& o = owner[static_cast<std::size_t>(slot)];
    if (o == std::thread::id()) o = std::this_thread::get_id();
    shared |= o != std::this_thread::get_id();
  });
  QVERIFY(!shared);
  int sum = 0;
  for (int c : perSlot) sum += c;
  QCOMPARE(sum, n);
}

void TestParallelFor::firstErrorIsRethrownAndStopsTheHandOut() {
  // Items of 100 us: all of them would take seconds; after the error at item 50 none is handed out.
  constexpr int kItems = 100000;
  std::atomic<int> started{0};
  bool caught = false;
  try {
    concurrency::parallelFor(kItems, 4, [&](int i) {
      ++started;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      if (i == 50) throw std::runtime_error("item 50 failed");
    });
  } catch (const std::runtime_error& e) {
    caught = std::string(e.what()) == "item 50 failed";
  }
  QVERIFY(caught);
  QVERIFY2(started < kItems / 2, qPrintable(QString("%1 of %2 items started").arg(started.load()).arg(kItems)));
}

void TestParallelFor::cancelStopsTheHandOut() {
  std::atomic<bool> cancel{false};
  std::atomic<int> done{0};
  concurrency::parallelFor(100000, 2, [&](int i) {
    ++done;
    if (i == 10) cancel = true;
  }, &cancel);
  QVERIFY2(done < 1000, qPrintable(QString::number(done)));
}

void TestParallelFor::jobQueueRunsAllAndKeepsTheFirstError() {
  {
    std::atomic<int> done{0};
    concurrency::JobQueue q(3, 4);
    for (int i = 0; i < 200; ++i) q.submit([&] { ++done; });
    q.finish();
    QCOMPARE(done.load(), 200);
    QVERIFY(!q.error());
  }
  std::atomic<int> done{0};
  concurrency::JobQueue q(2, 2);
  for (int i = 0; i < 100; ++i)
    q.submit([&, i] {
      if (i == 5) throw std::runtime_error("job 5");
      ++done;
    });
  q.finish();
  QVERIFY(q.error());
  try {
    std::rethrow_exception(q.error());
  } catch (const std::runtime_error& e) {
    QCOMPARE(std::string(e.what()), std::string("job 5"));
  }
  QVERIFY2(done < 99, "jobs waiting after the failure are dropped");
}

QTEST_GUILESS_MAIN(TestParallelFor)
#include "test_parallel_for.moc"
