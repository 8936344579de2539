#include "concurrency/parallel_for.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace hocap::concurrency {

int threadsFor(int requested) { return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

int slotsFor(int n, int threads) { return std::clamp(threads, 1, std::max(1, n)); }

void parallelFor(int n, int threads, const std::function<void(int)>& work, const std::atomic<bool>* cancel) {
  parallelFor(n, threads, std::function<void(int, int)>([&work](int i, int) { work(i); }), cancel);
}

void parallelFor(int n, int threads, const std::function<void(int, int)>& work, const std::atomic<bool>* cancel) {
  if (n <= 0) return;
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failureMutex;
  auto run = [&](int slot) {
    for (int i; (i = next++) < n;) {
      if (cancel && cancel->load()) return;
      try {
        work(i, slot);
      } catch (...) {
        std::lock_guard lock(failureMutex);
        if (!failure) failure = std::current_exception();
        next = n;  // no further items: the first error is the run's
        return;
      }
    }
  };
  const int extra = slotsFor(n, threads) - 1;
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(extra));
  for (int t = 1; t <= extra; ++t) pool.emplace_back(run, t);
  run(0);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace hocap::concurrency
