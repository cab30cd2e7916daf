#include "berth/mppi/tools/thread_pool.hpp"

#include <algorithm>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace berth::mppi {
namespace {
constexpr int kIdleSpin = 20000;  // ~0.1 ms of pause instructions before a worker sleeps
constexpr int kWaitSpin = 4000;   // the caller's spin on chunks in progress before it yields
inline void cpuRelax() {  // a spin-wait hint to the core; nothing on other architectures
#if defined(__x86_64__)
  _mm_pause();
#elif defined(__aarch64__)
  __asm__ __volatile__("yield");
#endif
}
inline std::uint32_t generationOf(std::uint64_t s) { return std::uint32_t(s >> 32); }
}  // namespace

ThreadPool::ThreadPool(int threads) : threads_(std::max(1, threads)) {
  for (int i = 1; i < threads_; ++i) workers_.emplace_back([this] { worker(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

bool ThreadPool::claim(std::uint32_t gen, bool from_back, int& chunk) {
  std::uint64_t s = state_.load(std::memory_order_acquire);
  for (;;) {
    if (generationOf(s) != gen) return false;
    const auto front = std::uint32_t(s >> 16) & 0xffffu, back = std::uint32_t(s) & 0xffffu;
    if (front >= back) return false;
    const std::uint64_t next = from_back ? s - 1 : s + (std::uint64_t(1) << 16);
    if (state_.compare_exchange_weak(s, next, std::memory_order_acq_rel, std::memory_order_acquire)) {
      chunk = int(from_back ? back - 1 : front);
      return true;
    }
  }
}

void ThreadPool::work(std::uint32_t gen, const Job& job, bool from_back) {
  int c = 0;
  while (claim(gen, from_back, c)) {
    const int begin = c * job.grain;
    (*job.f)(begin, std::min(job.n, begin + job.grain));
    done_.fetch_add(1, std::memory_order_acq_rel);
  }
}

void ThreadPool::run(int n, const std::function<void(int, int)>& f, int grain) {
  if (n <= 0) return;
  if (grain <= 0) grain = std::max(1, n / (8 * threads_));
  grain = std::max(grain, (n + kMaxChunks - 1) / kMaxChunks);
  if (threads_ == 1 || n <= grain) {
    f(0, n);
    return;
  }
  const Job job{&f, n, grain, (n + grain - 1) / grain};
  // No chunk of the previous generation is unclaimed or running here, so no worker reads these.
  job_f_.store(job.f, std::memory_order_relaxed);
  job_n_.store(job.n, std::memory_order_relaxed);
  job_grain_.store(job.grain, std::memory_order_relaxed);
  job_chunks_.store(job.chunks, std::memory_order_relaxed);
  done_.store(0, std::memory_order_relaxed);
  ++generation_;
  state_.store((std::uint64_t(generation_) << 32) | std::uint64_t(job.chunks),  // front 0, back chunks
               std::memory_order_seq_cst);                                      // publishes the job
  if (sleepers_.load(std::memory_order_seq_cst) > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }  // a worker between its check and its wait
    wake_.notify_all();
  }
  work(generation_, job, /*from_back=*/false);
  // Every chunk is claimed; wait for those still running on other threads.
  for (int i = 0; done_.load(std::memory_order_acquire) < job.chunks; ++i) {
    if (i < kWaitSpin) {
      cpuRelax();
    } else {
      std::this_thread::yield();
    }
  }
}

void ThreadPool::worker() {
  std::uint32_t seen = 0;
  for (;;) {
    std::uint64_t s = state_.load(std::memory_order_acquire);
    for (int i = 0; generationOf(s) == seen && !stop_.load(std::memory_order_relaxed); ++i) {
      if (i < kIdleSpin) {
        cpuRelax();
      } else {
        std::unique_lock<std::mutex> lock(mutex_);
        sleepers_.fetch_add(1, std::memory_order_seq_cst);
        wake_.wait(lock, [&] {
          return stop_.load() || generationOf(state_.load(std::memory_order_seq_cst)) != seen;
        });
        sleepers_.fetch_sub(1, std::memory_order_relaxed);
        i = 0;
      }
      s = state_.load(std::memory_order_acquire);
    }
    if (stop_.load()) return;
    seen = generationOf(s);
    // Read after the generation (acquire): this generation's job, or a later one's, in which case
    // every claim below fails on the generation check.
    const Job job{job_f_.load(std::memory_order_relaxed), job_n_.load(std::memory_order_relaxed),
                  job_grain_.load(std::memory_order_relaxed), job_chunks_.load(std::memory_order_relaxed)};
    work(seen, job, /*from_back=*/true);
  }
}

}  // namespace berth::mppi
