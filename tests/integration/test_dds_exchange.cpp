// Foundation multi-process test: two separate processes exchange a 3600-range LaserScan and a
// ThrustCommand over real Fast DDS on a private domain; the ping side checks every value.
#include "process_harness.hpp"

#include "berth/common/shm_ports.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <set>
#include <thread>

using namespace berth::testing;
using namespace std::chrono_literals;

TEST(DdsExchange, LaserScanAndThrustCommandBetweenTwoProcesses) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("dds_exchange"));
  const std::string d = std::to_string(domain.id());
  const int pong = procs.start("pong", {"berth_bench_dds", "--role", "pong", "--domain", d, "--count", "20", "--warmup", "0"});
  ASSERT_TRUE(procs.waitForLog(pong, "ready", 10s)) << procs.log(pong);
  const int ping = procs.start("ping", {"berth_bench_dds", "--role", "ping", "--domain", d, "--count", "20", "--warmup", "0"});
  const auto code = procs.waitExit(ping, 60s);
  ASSERT_TRUE(code.has_value()) << "ping did not finish\n" << procs.log(ping);
  EXPECT_EQ(*code, 0) << procs.log(ping) << "\n--- pong ---\n" << procs.log(pong);
  EXPECT_NE(procs.log(ping).find("\"count\": 20, \"errors\": 0"), std::string::npos) << procs.log(ping);
}

// Both transports work between processes (SHM + UDP is the default, UDP only on request), and a
// misspelt BERTH_DDS_TRANSPORT is refused by name before anything starts.
TEST(DdsExchange, EachTransportCarriesTheExchangeAndABadOneIsRefused) {
  for (const std::string transport : {"udp", "shm"}) {
    DomainLease domain;
    ProcessGroup procs(testOutputDir("dds_transport_" + transport));
    const std::string d = std::to_string(domain.id());
    const std::vector<std::string> env = {"BERTH_DDS_TRANSPORT=" + transport};
    const int pong = procs.start("pong", {"berth_bench_dds", "--role", "pong", "--domain", d, "--count", "5", "--warmup", "0"}, env);
    ASSERT_TRUE(procs.waitForLog(pong, "ready", 10s)) << procs.log(pong);
    const int ping = procs.start("ping", {"berth_bench_dds", "--role", "ping", "--domain", d, "--count", "5", "--warmup", "0"}, env);
    const auto code = procs.waitExit(ping, 60s);
    ASSERT_TRUE(code.has_value()) << transport << ": ping did not finish\n" << procs.log(ping);
    EXPECT_EQ(*code, 0) << transport << "\n" << procs.log(ping) << "\n--- pong ---\n" << procs.log(pong);
  }
  DomainLease domain;
  ProcessGroup procs(testOutputDir("dds_transport_bad"));
  const int bad = procs.start("bad", {"berth_sim", "--domain", std::to_string(domain.id())}, {"BERTH_DDS_TRANSPORT=tcp"});
  const auto code = procs.waitExit(bad, 20s);
  ASSERT_TRUE(code.has_value());
  EXPECT_NE(*code, 0);
  EXPECT_NE(procs.log(bad).find("BERTH_DDS_TRANSPORT='tcp': expected shm (the default) or udp"), std::string::npos)
      << procs.log(bad);
}

namespace {
/// The participant id a berth_bench_dds process logged with "ready", or -2 if none.
int loggedParticipantId(const std::string& log) {
  const std::string key = "ready (participant id ";
  const auto at = log.find(key);
  return at == std::string::npos ? -2 : std::atoi(log.c_str() + at + key.size());
}
}  // namespace

// Shared memory (the default) and a process restarted after kill -9 while its peer keeps
// running: Fast DDS 2.9 alone would give the new process the dead one's participant id, hence
// its ports, whose segment the peer still maps and writes into (eProsima/Fast-DDS#4728). Berth
// picks an id whose ports no live process maps, so every restart gets fresh ports and is served.
TEST(DdsExchange, ProcessRestartedAfterKillGetsFreshSharedMemoryPortsAndIsServed) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("dds_restart_after_kill"));
  const std::string d = std::to_string(domain.id());
  const std::vector<std::string> env = {"BERTH_DDS_TRANSPORT=shm"};
  const int pong = procs.start("pong", {"berth_bench_dds", "--role", "pong", "--domain", d, "--count", "10000000",
                                        "--warmup", "0"}, env);
  ASSERT_TRUE(procs.waitForLog(pong, "ready", 10s)) << procs.log(pong);
  const int pong_id = loggedParticipantId(procs.log(pong));
  std::set<int> killed;
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    const int busy = procs.start("busy" + std::to_string(round), {"berth_bench_dds", "--role", "ping", "--domain", d,
                                                                  "--count", "10000000", "--warmup", "0"}, env);
    ASSERT_TRUE(procs.waitForLog(busy, "ready", 10s)) << procs.log(busy);
    const int busy_id = loggedParticipantId(procs.log(busy));
    ASSERT_GE(busy_id, 0) << procs.log(busy);
    EXPECT_NE(busy_id, pong_id);
    EXPECT_EQ(killed.count(busy_id), 0u) << "participant id " << busy_id << " of a killed process was reused";
    std::this_thread::sleep_for(1500ms);  // round trips in full flow
    ASSERT_TRUE(procs.running(busy)) << procs.log(busy);
    procs.signal(busy, SIGKILL);
    ASSERT_TRUE(procs.waitExit(busy, 10s).has_value());
    killed.insert(busy_id);

    const int again = procs.start("restarted" + std::to_string(round), {"berth_bench_dds", "--role", "ping", "--domain",
                                                                        d, "--count", "20", "--warmup", "0"}, env);
    // Its own ports are mapped once it is ready: none may be one of a killed process.
    ASSERT_TRUE(procs.waitForLog(again, "ready", 10s)) << procs.log(again);
    const std::set<int> mapped = berth::dds::shmPortsMappedIn("/proc/" + std::to_string(procs.pid(again)) + "/maps");
    EXPECT_FALSE(mapped.empty()) << "no shared-memory port mapped: is shared memory on?";
    for (int id : killed) {
      EXPECT_EQ(mapped.count(berth::dds::metatrafficUnicastPort(domain.id(), id)), 0u) << "killed id " << id;
      EXPECT_EQ(mapped.count(berth::dds::userUnicastPort(domain.id(), id)), 0u) << "killed id " << id;
    }
    const auto code = procs.waitExit(again, 60s);
    ASSERT_TRUE(code.has_value()) << "restarted ping did not finish\n" << procs.log(again);
    EXPECT_EQ(*code, 0) << procs.log(again) << "\n--- pong ---\n" << procs.log(pong);
    EXPECT_NE(procs.log(again).find("\"count\": 20, \"errors\": 0"), std::string::npos) << procs.log(again);
    const int again_id = loggedParticipantId(procs.log(again));
    EXPECT_GE(again_id, 0) << procs.log(again);
    EXPECT_EQ(killed.count(again_id), 0u) << "the restarted process got the killed one's participant id " << again_id;
  }
}

TEST(DdsExchange, PingWithoutPeerFailsAfterTimeout) {
  // The exchange test must be able to fail: with no pong on the domain the ping reports it.
  DomainLease domain;
  ProcessGroup procs(testOutputDir("dds_no_peer"));
  const int ping = procs.start("ping", {"berth_bench_dds", "--role", "ping", "--domain", std::to_string(domain.id()),
                                        "--count", "1", "--peer-timeout", "2"});
  const auto code = procs.waitExit(ping, 40s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 1);
  EXPECT_NE(procs.log(ping).find("no pong matched"), std::string::npos) << procs.log(ping);
}

TEST(ProcessHarness, KillsChildrenOnStop) {
  ProcessGroup procs(testOutputDir("harness_kill"));
  const int p = procs.start("sleeper", {"/bin/sleep", "60"});
  EXPECT_TRUE(procs.running(p));
  procs.stopAll(500ms);
  EXPECT_FALSE(procs.running(p));
  EXPECT_EQ(procs.waitExit(p, 1s).value_or(-1), 128 + SIGTERM);
}

TEST(ProcessHarness, BadArgumentsExitTwo) {
  ProcessGroup procs(testOutputDir("harness_usage"));
  const int p = procs.start("bad", {"berth_bench_dds", "--role", "sideways"});
  EXPECT_EQ(procs.waitExit(p, 10s).value_or(-1), 2);
  EXPECT_NE(procs.log(p).find("--role"), std::string::npos);
}
