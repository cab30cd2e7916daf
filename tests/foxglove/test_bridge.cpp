// berth_foxglove during a docking run with the real berth_sim, berth_perception and berth_mppi,
// watched by Foxglove's own npm client and decoders (tests/foxglove/bridge_check.mjs, installed by
// ctest's Npm.InstallFoxgloveClient): schemas, decoded values, 20 clients at once and hostile
// clients, all in one run that must still dock. And the bridge's command-line errors.
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>

using namespace berth::testing;
using namespace std::chrono_literals;

namespace {

int foxShell(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string foxMatch(const std::string& text, const std::string& re) {
  std::smatch m;
  return std::regex_search(text, m, std::regex(re)) ? std::string(m[1]) : std::string();
}

// Starts the bridge on a free port (--port 0) and returns its ws:// URL ("" on failure).
std::string startBridge(ProcessGroup& procs, const DomainLease& domain, int& index) {
  index = procs.start("foxglove", {"berth_foxglove", "--domain", std::to_string(domain.id()), "--port", "0"});
  if (!procs.waitForLog(index, "ready: ws://", 10s)) return "";
  const std::string port = foxMatch(procs.log(index), "ready: ws://127\\.0\\.0\\.1:([0-9]+)");
  return port.empty() ? "" : "ws://127.0.0.1:" + port;
}

}  // namespace

TEST(FoxgloveBridge, DockingRunWatchedByFoxgloveClients) {
  ASSERT_EQ(foxShell("test -x '" BERTH_NODE "'"), 0)
      << "node (Node.js) is not installed: launch_scripts/common.sh installs Debian's nodejs + npm";
  ASSERT_EQ(foxShell("test -d " BERTH_NPM_FOX_MODULES "/@foxglove/ws-protocol"), 0)
      << BERTH_NPM_FOX_MODULES << ": no @foxglove/ws-protocol (ctest's Npm.InstallFoxgloveClient did not run)";
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("foxglove_bridge"));
  int fox = -1;
  const std::string url = startBridge(procs, domain, fox);
  ASSERT_FALSE(url.empty()) << procs.log(fox);
  const std::string out = procs.logDir() + "/bridge_check.json";
  const int client = procs.start("clients", {BERTH_NODE, BERTH_BRIDGE_CHECK, BERTH_NPM_FOX_MODULES, url, out, BERTH_LAYOUT});
  ASSERT_TRUE(procs.waitForLog(client, "ready:", 30s)) << procs.log(client) << procs.log(fox);

  const std::string run_dir = procs.logDir() + "/run";
  const int perc = procs.start("perception", {"berth_perception", "--domain", d, "--out", run_dir});
  const int mppi = procs.start("mppi", {"berth_mppi", "--domain", d});
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--out", run_dir, "--scenario", "front", "--seed",
                                      "11", "--param", "linger_s=0.5"});
  const auto sim_rc = procs.waitExit(sim, 500s);
  procs.signal(client, SIGTERM);
  const auto client_rc = procs.waitExit(client, 20s);
  procs.signal(mppi, SIGTERM);
  procs.signal(perc, SIGTERM);
  procs.waitExit(mppi, 10s);
  procs.signal(fox, SIGTERM);
  const auto fox_rc = procs.waitExit(fox, 10s);
  const std::string result = readTextFile(run_dir + "/result.json");

  EXPECT_EQ(client_rc.value_or(-1), 0) << procs.log(client);
  std::cout << procs.log(client);
  EXPECT_EQ(sim_rc.value_or(-1), 0) << procs.log(sim);
  EXPECT_EQ(foxMatch(result, "\"outcome\":\\s*\"([a-z_]+)\""), "docked") << result;
  EXPECT_EQ(fox_rc.value_or(-1), 0) << procs.log(fox);
  const std::string fox_log = procs.log(fox);
  // The stalled client: its frames were dropped or it was dropped; the others were served.
  const std::string dropped = foxMatch(fox_log, "frames sent, ([0-9]+) dropped");
  const std::string clients_dropped = foxMatch(fox_log, "dropped, ([0-9]+) clients dropped");
  EXPECT_TRUE(std::atoi(dropped.c_str()) > 0 || std::atoi(clients_dropped.c_str()) >= 2) << fox_log;
  std::cout << foxMatch(fox_log, "(stopped: [^\n]*)") << "\n"
            << foxMatch(procs.log(mppi), "(final: cycle time[^\n]*)") << "\n";
}

TEST(FoxgloveBridge, RejectsBadCommandLines) {
  const std::string bin = binDir() + "/berth_foxglove";
  for (const std::string& bad : {"--port abc", "--port 70000", "--port 1.5", "--address not-an-ip", "--address ''",
                                "--param server.queue_frames=0", "--param server.nope=1", "--bogus"}) {
    EXPECT_EQ(foxShell(bin + " --check-config " + bad + " >/dev/null 2>&1"), 2) << bad;
  }
  EXPECT_EQ(foxShell(bin + " --check-config --address ::1 --port 0 >/dev/null 2>&1"), 0);
  EXPECT_EQ(foxShell(bin + " --help | grep -q server.queue_frames"), 0);
}

TEST(FoxgloveBridge, BusyPortIsAnErrorNamingIt) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("foxglove_busy_port"));
  int first = -1;
  const std::string url = startBridge(procs, domain, first);
  ASSERT_FALSE(url.empty()) << procs.log(first);
  const std::string port = url.substr(url.rfind(':') + 1);
  const int second = procs.start("second", {"berth_foxglove", "--domain", std::to_string(domain.id()), "--port", port});
  EXPECT_EQ(procs.waitExit(second, 10s).value_or(-1), 1) << procs.log(second);
  EXPECT_NE(procs.log(second).find("cannot listen on 127.0.0.1:" + port), std::string::npos) << procs.log(second);
}

namespace {

/// The nice value of every thread of process `pid` (field 19 of /proc/PID/task/TID/stat).
std::vector<int> threadNiceValues(int pid) {
  std::vector<int> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream f(e.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::istringstream rest(stat.substr(stat.rfind(')') + 2));  // after "pid (comm) "
    std::string field;
    for (int k = 3; k <= 19 && rest >> field; ++k) {
    }
    out.push_back(std::stoi(field));
  }
  return out;
}

}  // namespace

// The bridge is a viewer: every one of its threads (DDS, server) runs below the components'
// priority (process.nice, default 10), so under CPU contention the control loop wins.
TEST(FoxgloveBridge, EveryThreadRunsBelowTheControlLoopsPriority) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("foxglove_nice"));
  int fox = -1;
  ASSERT_FALSE(startBridge(procs, domain, fox).empty()) << procs.log(fox);
  const std::vector<int> nice = threadNiceValues(procs.pid(fox));
  ASSERT_GE(nice.size(), 3u);  // main, server and DDS threads
  for (const int n : nice) EXPECT_GE(n, 10);
  int plain = -1;
  DomainLease domain2;
  plain = procs.start("plain", {"berth_foxglove", "--domain", std::to_string(domain2.id()), "--port", "0",
                                "--param", "process.nice=0"});
  ASSERT_TRUE(procs.waitForLog(plain, "ready: ws://", 10s)) << procs.log(plain);
  errno = 0;
  const int own = getpriority(PRIO_PROCESS, 0);  // process.nice=0 leaves the priority it was started with
  for (const int n : threadNiceValues(procs.pid(plain))) EXPECT_EQ(n, own);
}
