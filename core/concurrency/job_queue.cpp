#include "concurrency/job_queue.h"

#include <algorithm>
#include <stdexcept>

namespace hocap::concurrency {

JobQueue::JobQueue(int threads, std::size_t capacity) : capacity_(std::max<std::size_t>(1, capacity)) {
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { work(); });
}

JobQueue::~JobQueue() { finish(); }

void JobQueue::submit(std::function<void()> job) {
  std::unique_lock lock(mutex_);
  if (stopping_) throw std::logic_error("JobQueue::submit after finish");
  space_.wait(lock, [&] { return queue_.size() < capacity_ || error_; });
  if (error_) return;
  queue_.push_back(std::move(job));
  ready_.notify_one();
}

std::exception_ptr JobQueue::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void JobQueue::finish() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
  }
  ready_.notify_all();
  for (auto& t : threads_) t.join();
  threads_.clear();
}

void JobQueue::work() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mutex_);
      ready_.wait(lock, [&] { return !queue_.empty() || stopping_; });
      if (queue_.empty()) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      space_.notify_one();
    }
    try {
      job();
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
      queue_.clear();
      space_.notify_all();
    }
  }
}

}  // namespace hocap::concurrency
