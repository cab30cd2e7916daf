// Foundation multi-process test: two separate processes exchange a 3600-range LaserScan and a
// ThrustCommand over real Fast DDS on a private domain; the ping side checks every value.
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <csignal>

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
