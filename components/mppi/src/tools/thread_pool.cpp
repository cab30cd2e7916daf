#include "berth/mppi/tools/thread_pool.hpp"

#include <algorithm>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace berth::mppi {
namespace {
constexpr int kSpin = 20000;  // ~0.1 ms of pause instructions
inline void cpuRelax() {
#if defined(__x86_64__)
  _mm_pause();
#endif
}
}  // namespace

ThreadPool::ThreadPool(int threads) : threads_(std::max(1, threads)) {
  for (int i = 1; i < threads_; ++i) workers_.emplace_back([this, i] { worker(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run(int n, const std::function<void(int, int)>& f) {
  if (threads_ == 1 || n <= 1) {
    f(0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &f;
    job_n_ = n;
    pending_.store(threads_ - 1);
    generation_.fetch_add(1);
  }
  start_cv_.notify_all();
  f(0, int(std::int64_t(n) / threads_));
  // The blocks are equal, so the others finish at about the same time: spin briefly first.
  for (int i = 0; i < kSpin && pending_.load(std::memory_order_acquire) != 0; ++i) cpuRelax();
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [this] { return pending_.load() == 0; });
  job_ = nullptr;
}

void ThreadPool::worker(int index) {
  std::uint64_t seen = 0;
  for (;;) {
    const std::function<void(int, int)>* job = nullptr;
    int n = 0;
    {
      // Jobs of one cycle follow each other within microseconds: spin a little before sleeping.
      for (int i = 0; i < kSpin && generation_.load(std::memory_order_acquire) == seen; ++i) cpuRelax();
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_.load() != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      n = job_n_;
    }
    const int begin = int(std::int64_t(n) * index / threads_);
    const int end = int(std::int64_t(n) * (index + 1) / threads_);
    (*job)(begin, end);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_.fetch_sub(1) == 1) done_cv_.notify_one();
    }
  }
}

}  // namespace berth::mppi
