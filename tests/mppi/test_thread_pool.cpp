// The rollout thread pool: every index exactly once, whatever the thread count, grain and timing;
// a slow or late worker never loses or repeats work; back-to-back runs reuse the workers.
#include "berth/mppi/tools/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace berth::mppi {
namespace {

// Runs `pool` over n items and returns how often each index was visited.
std::vector<int> visits(ThreadPool& pool, int n, int grain, bool slow_first_chunk = false) {
  std::vector<std::atomic<int>> count(static_cast<std::size_t>(n));
  pool.run(
      n,
      [&](int begin, int end) {
        ASSERT_LE(0, begin);
        ASSERT_LT(begin, end);
        ASSERT_LE(end, n);
        if (slow_first_chunk && begin == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        for (int i = begin; i < end; ++i) count[static_cast<std::size_t>(i)].fetch_add(1);
      },
      grain);
  std::vector<int> out;
  for (auto& c : count) out.push_back(c.load());
  return out;
}

TEST(ThreadPool, EveryIndexExactlyOnce) {
  for (int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int n : {1, 2, 7, 64, 128, 1000}) {
      for (int grain : {0, 1, 3, 16, 5000}) {
        for (int rep = 0; rep < 20; ++rep) {
          const auto v = visits(pool, n, grain);
          for (int i = 0; i < n; ++i) {
            ASSERT_EQ(v[static_cast<std::size_t>(i)], 1)
                << "index " << i << " of " << n << ", grain " << grain << ", " << threads << " threads";
          }
        }
      }
    }
  }
}

TEST(ThreadPool, SlowChunkAndSleepingWorkersLoseNothing) {
  ThreadPool pool(2);
  for (int rep = 0; rep < 5; ++rep) {
    // Long enough between runs for the worker to stop spinning and sleep on the condition variable.
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
    const auto v = visits(pool, 256, 8, /*slow_first_chunk=*/true);
    for (int i = 0; i < 256; ++i) ASSERT_EQ(v[static_cast<std::size_t>(i)], 1) << i;
  }
}

TEST(ThreadPool, BothThreadsTakePartWhenTheWorkIsLong) {
  ThreadPool pool(2);
  std::atomic<int> on_caller{0}, elsewhere{0};
  const auto caller = std::this_thread::get_id();
  pool.run(
      64,
      [&](int, int) {
        std::this_thread::sleep_for(std::chrono::microseconds(500));
        (std::this_thread::get_id() == caller ? on_caller : elsewhere).fetch_add(1);
      },
      1);
  EXPECT_EQ(on_caller.load() + elsewhere.load(), 64);
  EXPECT_GT(elsewhere.load(), 0);  // the worker woke and took chunks
  EXPECT_GT(on_caller.load(), 0);
}

// The caller claims from the front and the worker from the back, so each thread's share is one
// contiguous block: the caller's starts at 0, the worker's ends at n. Which thread takes how much
// is the OS's choice (under a sanitizer beside other tests the worker may wake only at the end,
// or not at all): the test checks the shape on every run and asks for both threads on some run.
TEST(ThreadPool, CallerTakesThePrefixWorkerTheSuffix) {
  ThreadPool pool(2);
  const auto caller = std::this_thread::get_id();
  bool both_seen = false;
  for (int rep = 0; rep < 50 && !(both_seen && rep >= 5); ++rep) {
    std::vector<std::atomic<int>> by_caller(64);
    pool.run(
        64,
        [&](int b, int) {
          std::this_thread::sleep_for(std::chrono::microseconds(300));
          by_caller[static_cast<std::size_t>(b)].store(std::this_thread::get_id() == caller ? 1 : 0);
        },
        1);
    int switches = 0;
    for (std::size_t i = 1; i < by_caller.size(); ++i) switches += by_caller[i].load() != by_caller[i - 1].load();
    ASSERT_LE(switches, 1) << "run " << rep << ": a thread's chunks are not one block";
    if (switches == 1) {
      ASSERT_EQ(by_caller.front().load(), 1) << "run " << rep << ": the caller's block is not the prefix";
      ASSERT_EQ(by_caller.back().load(), 0) << "run " << rep << ": the worker's block is not the suffix";
      both_seen = true;
    }
  }
  EXPECT_TRUE(both_seen) << "in 50 runs of 64 x 0.3 ms the worker never took a chunk";
}

TEST(ThreadPool, MoreItemsThanChunksStillCoverEverything) {
  ThreadPool pool(2);
  const int n = 3 * ThreadPool::kMaxChunks + 7;
  const auto v = visits(pool, n, 1);
  for (int i = 0; i < n; ++i) ASSERT_EQ(v[static_cast<std::size_t>(i)], 1) << i;
}

TEST(ThreadPool, EmptyAndTrivialRuns) {
  ThreadPool pool(2);
  int calls = 0;
  pool.run(0, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
  pool.run(1, [&](int b, int e) {
    EXPECT_EQ(b, 0);
    EXPECT_EQ(e, 1);
    ++calls;
  });
  EXPECT_EQ(calls, 1);
  ThreadPool zero(0);  // fewer than one thread means the caller alone
  EXPECT_EQ(zero.threads(), 1);
}

}  // namespace
}  // namespace berth::mppi
