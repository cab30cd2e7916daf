// Test helper: a short berth_sim run (constant-thrust controller) recorded over DDS by one or more
// berth_record processes at once (e.g. one per storage), optionally watched by a RawCollector.
#pragma once

#include "process_harness.hpp"
#include "raw_collector.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace berth::testing {

struct BagRecorder {
  std::string dir;                 ///< the bag folder (--out)
  std::vector<std::string> flags;  ///< e.g. {"--storage", "sqlite3"}
};

inline std::vector<std::string> bagSimArgs(const DomainLease& d, const std::string& out, const std::string& max_time) {
  return {"berth_sim", "--domain", std::to_string(d.id()), "--out", out, "--start", "2,-6,10",
          "--param", "lockstep.require_perception=false", "--param", "episode.max_time=" + max_time,
          "--param", "linger_s=0.5", "--param", "lockstep.startup_timeout_s=20"};
}

// Records berth_sim + the constant-thrust controller with every recorder while `capture` listens.
inline void recordSimRun(ProcessGroup& procs, const DomainLease& domain, const std::vector<BagRecorder>& recorders,
                         RawCollector* capture) {
  using namespace std::chrono_literals;
  const StopAllOnExit stop(procs);  // nothing of this run outlives the caller's lease
  std::vector<int> recs;
  for (std::size_t k = 0; k < recorders.size(); ++k) {
    std::vector<std::string> argv = {"berth_record", "--domain", std::to_string(domain.id()), "--out",
                                     recorders[k].dir};
    argv.insert(argv.end(), recorders[k].flags.begin(), recorders[k].flags.end());
    recs.push_back(procs.start("record" + std::to_string(k), argv));
    ASSERT_TRUE(procs.waitForLog(recs.back(), "ready", 10s)) << procs.log(recs.back());
  }
  // The simulator first (in lockstep it waits for the controller), then the controller once every
  // recorder has matched every simulator topic: a 3 s episode runs in a fraction of a wall second,
  // over before a late recorder would have matched anything.
  const int sim = procs.start("sim", bagSimArgs(domain, procs.logDir() + "/run", "3"));
  for (const int rec : recs) {
    for (const char* topic : {"/scan", "/odom", "/clock", "/tf", "/tf_static", "/episode"}) {
      ASSERT_TRUE(procs.waitForLog(rec, std::string("recording ") + topic + ": publisher matched", 15s))
          << topic << "\n" << procs.log(rec) << procs.log(sim);
    }
  }
  // The test's own capture too: a recorder that matched the simulator's /tf before it did had
  // recorded a first sample the capture never saw (fresh-clone CI, ASan, a loaded machine).
  if (capture) {
    for (const std::string& topic : capture->topics()) {
      if (topic == "/cmd_thrust") continue;  // the controller's, matched through --wait-readers
      ASSERT_TRUE(capture->waitMatched(topic, 1, 15s)) << "the test's capture never matched " << topic << "\n"
                                                       << procs.log(sim);
    }
  }
  // --wait-readers: the controller answers only once its writer has matched every /cmd_thrust
  // reader — the simulator, the recorders and the test's own capture. The readers matching first
  // is not enough: commands written before the writer saw a reader never reach it (under ASan that
  // lost every /cmd_thrust of the run).
  const std::string readers = std::to_string(1 + recs.size() + (capture ? 1 : 0));
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()),
                                             "--thrust", "4,3,1,-0.5", "--wait-readers", readers});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s)) << procs.log(ctl);
  for (const int rec : recs) {
    ASSERT_TRUE(procs.waitForLog(rec, "recording /cmd_thrust: publisher matched", 15s)) << procs.log(rec);
  }
  const auto code = procs.waitExit(sim, 60s);
  ASSERT_TRUE(code.has_value()) << procs.log(sim);
  ASSERT_EQ(*code, 0) << procs.log(sim);
  if (capture) capture->waitCount("/odom", 1, 1s);
  std::this_thread::sleep_for(300ms);
  for (const int rec : recs) procs.signal(rec, SIGTERM);
  for (std::size_t k = 0; k < recs.size(); ++k) {
    const auto rc = procs.waitExit(recs[k], 10s);
    ASSERT_TRUE(rc.has_value()) << "berth_record did not stop on SIGTERM\n" << procs.log(recs[k]);
    ASSERT_EQ(*rc, 0) << procs.log(recs[k]);
    ASSERT_TRUE(std::filesystem::exists(recorders[k].dir + "/metadata.yaml")) << procs.log(recs[k]);
  }
}

}  // namespace berth::testing
