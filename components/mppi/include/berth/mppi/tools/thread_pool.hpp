// A small persistent thread pool for the rollouts. run(n, f) calls f(begin, end) on chunks of
// [0, n) until all are done; the caller's thread works too. Chunks are claimed one at a time: the
// caller from the front, the workers from the back, meeting where the work ends. Threads on time
// keep taking the same chunks cycle after cycle (the data stays in their caches), and a worker
// that wakes late or is preempted by the OS only delays the chunk it holds, never a fixed half of
// the work: the caller takes what the worker has not. Results must not depend on which thread ran
// which chunk (the optimizer keeps every sample and every step independent).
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

  static constexpr int kMaxChunks = 0xffff;

  int threads() const { return threads_; }
  /// f(begin, end) on chunks of `grain` items covering [0, n) once each (grain <= 0: about eight
  /// chunks per thread; at most kMaxChunks chunks). Returns when every chunk is done. Not reentrant.
  void run(int n, const std::function<void(int, int)>& f, int grain = 0);

 private:
  struct Job {
    const std::function<void(int, int)>* f;
    int n, grain, chunks;
  };
  void worker();
  /// Claims the next chunk of generation `gen` from the front (or the back); false when that
  /// generation has none left (or has been replaced).
  bool claim(std::uint32_t gen, bool from_back, int& chunk);
  void work(std::uint32_t gen, const Job& job, bool from_back);

  int threads_;
  std::vector<std::thread> workers_;
  // (generation << 32) | (front << 16) | back: chunks [front, back) are unclaimed. A claim is a
  // CAS on the whole word, so a worker still holding an old generation can never take a chunk of
  // the next one.
  std::atomic<std::uint64_t> state_{0};
  std::uint32_t generation_ = 0;  // the caller's copy
  // The job of the current generation; written only while no chunk of any generation is unclaimed
  // or unfinished, read by workers after seeing the generation.
  std::atomic<const std::function<void(int, int)>*> job_f_{nullptr};
  std::atomic<int> job_n_{0}, job_grain_{1}, job_chunks_{0};
  std::atomic<int> done_{0};  // chunks finished in the current generation
  std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace berth::mppi
