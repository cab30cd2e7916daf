// A small persistent thread pool for the rollouts: run(n, f) calls f(i) for i in [0, n) split
// into `threads` contiguous blocks, the caller's thread doing block 0, and returns when all are
// done. Results must not depend on the split (the optimizer keeps every sample independent).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace berth::mppi {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return threads_; }
  /// f(begin, end) on each block; blocks are [n*t/threads, n*(t+1)/threads).
  void run(int n, const std::function<void(int, int)>& f);

 private:
  void worker(int index);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  bool stop_ = false;
};

}  // namespace berth::mppi
