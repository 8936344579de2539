#pragma once
// Jobs run on `threads` threads in the order they were given, at most `capacity` waiting, for a
// producer that can only read serially (a bag: rosbag is not thread-safe) and hands the heavy
// part (encoding, writing) on without holding all of it in memory. parallelFor's exception
// policy: the first job that throws is kept (error()), the jobs still waiting are dropped and
// submit() takes no more, so nothing is written after a failure the caller has not seen.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hocap::concurrency {

class JobQueue {
 public:
  JobQueue(int threads, std::size_t capacity);
  ~JobQueue();  // finish()
  JobQueue(const JobQueue&) = delete;
  JobQueue& operator=(const JobQueue&) = delete;

  // Waits while `capacity` jobs are waiting; after a failure the job is dropped.
  void submit(std::function<void()> job);
  std::exception_ptr error() const;
  // Runs what is still waiting, then joins the threads; submit() after it is a logic error.
  void finish();

 private:
  void work();

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

}  // namespace hocap::concurrency
