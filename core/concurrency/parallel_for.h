#pragma once
// The one way work is spread over threads in core/: items 0..n-1 handed out in order from a
// shared counter to up to `threads` threads, the calling thread among them (a run with one
// thread starts no thread at all). One exception policy for every stage: the first exception
// an item throws stops the hand-out of further items and is rethrown to the caller once every
// thread has finished its current item; items that want to survive their own errors (a view's
// frame lost to an OpenCV error) catch them inside `work`. A set `cancel` stops the hand-out the
// same way, without an exception: the caller checks it afterwards.
//
// Hand-rolled rather than cv::parallel_for_ or TBB: those split ranges into stripes of their
// own choosing, while the stages need items taken in order (frames warm-started from the
// previous one a thread did, progress counted per item) and errors carried out as they were.
#include <atomic>
#include <functional>

namespace hocap::concurrency {

void parallelFor(int n, int threads, const std::function<void(int)>& work, const std::atomic<bool>* cancel = nullptr);

// The same, with the slot of the thread that does item i (0 .. slotsFor(n, threads) - 1), for
// state one thread keeps between its items (a rasterizer, a model session) without a lock.
void parallelFor(int n, int threads, const std::function<void(int item, int slot)>& work, const std::atomic<bool>* cancel = nullptr);
int slotsFor(int n, int threads);

// The threads to use when a caller asked for `requested` (0 or less: one per core).
int threadsFor(int requested);

}  // namespace hocap::concurrency
