// berth_foxglove during a docking run with the real berth_sim, berth_perception and berth_mppi,
// watched by Foxglove's own npm client and decoders (tests/foxglove/bridge_check.mjs, installed by
// ctest's Npm.InstallFoxgloveClient): schemas, decoded values, 20 clients at once and hostile
// clients, all in one run that must still dock. And the bridge's command-line errors, its listen
// address (127.0.0.1 by default; another one warns) and the drops it counts in /diagnostics.
#include "berth/common/dds.hpp"
#include "berth/common/diagnostics.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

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
std::string startBridge(ProcessGroup& procs, const DomainLease& domain, int& index,
                        const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {"berth_foxglove", "--domain", std::to_string(domain.id()), "--port", "0"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  index = procs.start("foxglove", argv);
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

// --- the listen address (issue #15: 127.0.0.1 by default; --address changes it, with a warning) ---

namespace {

void requireFoxgloveClient() {
  ASSERT_EQ(foxShell("test -x '" BERTH_NODE "'"), 0)
      << "node (Node.js) is not installed: launch_scripts/common.sh installs Debian's nodejs + npm";
  ASSERT_EQ(foxShell("test -d " BERTH_NPM_FOX_MODULES "/@foxglove/ws-protocol"), 0)
      << BERTH_NPM_FOX_MODULES << ": no @foxglove/ws-protocol (ctest's Npm.InstallFoxgloveClient did not run)";
}

/// An IPv4 address of an interface of this machine that is up and not loopback ("" if none).
std::string nonLoopbackIPv4() {
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return "";
  std::string found;
  for (const ifaddrs* a = list; a && found.empty(); a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET || !(a->ifa_flags & IFF_UP) || (a->ifa_flags & IFF_LOOPBACK)) {
      continue;
    }
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if ((ntohl(in->sin_addr.s_addr) >> 24) == 127) continue;
    if (::inet_ntop(AF_INET, &in->sin_addr, text, sizeof text)) found = text;
  }
  ::freeifaddrs(list);
  return found;
}

/// Whether a TCP connection to address:port (IPv4) is accepted within 2 s; `why` says what happened.
bool tcpConnects(const std::string& address, int port, std::string& why) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, address.c_str(), &sa.sin_addr) != 1) {
    why = "not an IPv4 address";
    return false;
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    why = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) == 0;
  int err = ok ? 0 : errno;
  if (!ok && err == EINPROGRESS) {
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 2000) == 1) {
      socklen_t len = sizeof err;
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      ok = err == 0;
    } else {
      err = ETIMEDOUT;
    }
  }
  ::close(fd);
  why = ok ? "connected" : std::string("connect: ") + std::strerror(err);
  return ok;
}

const char* const kNotLoopbackWarning =
    "not loopback: anyone who reaches this port can watch every topic (the protocol has no authentication)";

}  // namespace

// --address 0.0.0.0: the bridge warns that anyone on the network can watch, and still serves a
// Foxglove client (on loopback, and on the machine's network address when it has one).
TEST(FoxgloveBridge, NonLoopbackAddressWarnsAndStillServes) {
  ASSERT_NO_FATAL_FAILURE(requireFoxgloveClient());
  DomainLease domain;
  ProcessGroup procs(testOutputDir("foxglove_any_address"));
  const int fox = procs.start("foxglove", {"berth_foxglove", "--domain", std::to_string(domain.id()), "--address",
                                           "0.0.0.0", "--port", "0"});
  ASSERT_TRUE(procs.waitForLog(fox, "ready: ws://", 10s)) << procs.log(fox);
  const std::string log = procs.log(fox);
  EXPECT_NE(log.find(std::string("[berth_foxglove] WARN: listening on 0.0.0.0, ") + kNotLoopbackWarning),
            std::string::npos)
      << log;
  const std::string port = foxMatch(log, "ready: ws://0\\.0\\.0\\.0:([0-9]+)");
  ASSERT_FALSE(port.empty()) << log;
  std::vector<std::string> hosts = {"127.0.0.1"};
  const std::string lan = nonLoopbackIPv4();
  if (lan.empty()) {
    std::cout << "this machine has no non-loopback IPv4 address: the bridge is probed on 127.0.0.1 only\n";
  } else {
    hosts.push_back(lan);
  }
  for (const auto& host : hosts) {
    const int probe = procs.start("probe_" + host, {BERTH_NODE, BERTH_FOX_PROBE, BERTH_NPM_FOX_MODULES,
                                                    "ws://" + host + ":" + port, "probe"});
    EXPECT_EQ(procs.waitExit(probe, 20s).value_or(-1), 0) << host << ":\n" << procs.log(probe) << log;
    EXPECT_NE(procs.log(probe).find("served: berth_foxglove, "), std::string::npos) << procs.log(probe);
    std::cout << host << ": " << procs.log(probe);
  }
  EXPECT_TRUE(procs.running(fox)) << procs.log(fox);
}

// The default listen address is 127.0.0.1 only: no warning, loopback connects, the machine's
// network address is refused (that half is skipped, saying why, on a machine without one).
TEST(FoxgloveBridge, DefaultAddressIsLoopbackOnly) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("foxglove_default_address"));
  int fox = -1;
  const std::string url = startBridge(procs, domain, fox);
  ASSERT_FALSE(url.empty()) << procs.log(fox);
  const int port = std::stoi(url.substr(url.rfind(':') + 1));
  EXPECT_EQ(procs.log(fox).find("not loopback"), std::string::npos) << procs.log(fox);
  std::string why;
  EXPECT_TRUE(tcpConnects("127.0.0.1", port, why)) << "127.0.0.1:" << port << ": " << why;
  const std::string lan = nonLoopbackIPv4();
  if (lan.empty()) GTEST_SKIP() << "this machine has no non-loopback IPv4 address: the refusal half is not checked";
  EXPECT_FALSE(tcpConnects(lan, port, why)) << "the default bridge accepted a connection on " << lan << ":" << port;
  std::cout << lan << ":" << port << ": " << why << "\n";
  EXPECT_TRUE(procs.running(fox)) << procs.log(fox);
}

// --- drops in /diagnostics (issue #15: bounded per-client queues, drop oldest, count drops) ---

namespace {

/// The bridge's status "berth_foxglove: bridge" as the test process reads it from /diagnostics.
class BridgeDiagnostics {
 public:
  struct Status {
    int level = -1;  ///< -1: none received yet
    std::string message;
    std::map<std::string, std::string> values;
    std::uint64_t number(const std::string& key) const {
      const auto it = values.find(key);
      return it == values.end() ? 0 : std::stoull(it->second);
    }
  };
  explicit BridgeDiagnostics(berth::dds::Participant& p) {
    sub_ = p.subscribe<diagnostic_msgs::msg::DiagnosticArray>(
        "/diagnostics", berth::dds::QosProfile::kDefault,
        [this](const diagnostic_msgs::msg::DiagnosticArray& a, const auto&) {
          for (const auto& s : a.status()) {
            if (s.name() != "berth_foxglove: bridge") continue;
            Status st{s.level(), s.message(), {}};
            for (const auto& kv : s.values()) st.values[kv.key()] = kv.value();
            std::lock_guard<std::mutex> l(m_);
            history_.push_back(st);
          }
        });
  }
  Status latest() {
    std::lock_guard<std::mutex> l(m_);
    return history_.empty() ? Status{} : history_.back();
  }
  /// Waits (wall) for a report satisfying `pred`; the last report either way.
  template <class Pred>
  Status waitFor(Pred pred, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    Status s = latest();
    while (!(s.level >= 0 && pred(s)) && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(20ms);
      s = latest();
    }
    return s;
  }

 private:
  std::mutex m_;
  std::vector<Status> history_;
  std::unique_ptr<berth::dds::Subscription<diagnostic_msgs::msg::DiagnosticArray>> sub_;
};

std::string describe(const BridgeDiagnostics::Status& s) {
  std::string out = "level " + std::to_string(s.level) + " '" + s.message + "'";
  for (const auto& [k, v] : s.values) out += " " + k + "=" + v;
  return out;
}

}  // namespace

// A client subscribes to /scan and stops reading; scans are published (from this process, over
// DDS) until its queue overflows. The bridge's /diagnostics, read here over DDS, must count the
// dropped frames (frames_dropped > 0) and be WARN while it drops, OK again once the scans stop
// (the counter kept), and agree with the bridge's exit line.
TEST(FoxgloveBridge, DiagnosticsCountTheFramesDroppedForAClientThatStopsReading) {
  ASSERT_NO_FATAL_FAILURE(requireFoxgloveClient());
  DomainLease domain;
  ProcessGroup procs(testOutputDir("foxglove_diagnostics_drops"));
  int fox = -1;
  // A small queue (8 frames) so that the drops start as soon as the sockets' buffers are full.
  const std::string url = startBridge(procs, domain, fox, {"--param", "server.queue_frames=8"});
  ASSERT_FALSE(url.empty()) << procs.log(fox);
  berth::dds::Participant part(domain.id(), "berth_foxglove_test");
  BridgeDiagnostics diag(part);
  auto scans = part.publisher<sensor_msgs::msg::LaserScan>("/scan", berth::dds::QosProfile::kSensorData);

  const auto before = diag.waitFor([](const auto&) { return true; }, 5s);
  ASSERT_GE(before.level, 0) << "no status 'berth_foxglove: bridge' on /diagnostics within 5 s\n" << procs.log(fox);
  for (const char* key : {"frames_dropped", "samples_dropped", "frames_sent", "clients"}) {
    EXPECT_EQ(before.values.count(key), 1u) << key << " missing: " << describe(before);
  }
  EXPECT_EQ(before.number("frames_dropped"), 0u) << describe(before);
  EXPECT_EQ(before.level, berth::dds::diag_level::kOk) << describe(before);

  const int stalled = procs.start("stalled", {BERTH_NODE, BERTH_FOX_PROBE, BERTH_NPM_FOX_MODULES, url, "stall", "/scan"});
  ASSERT_TRUE(procs.waitForLog(stalled, "subscribed", 20s)) << procs.log(stalled);

  sensor_msgs::msg::LaserScan scan;  // a full scan: 3600 ranges and intensities (~29 kB)
  scan.header().frame_id("lidar");
  scan.angle_min(-3.14159265f);
  scan.angle_increment(0.0017453293f);
  scan.range_max(50.0f);
  scan.ranges(std::vector<float>(3600, 5.0f));
  scan.intensities(std::vector<float>(3600, 1.0f));
  auto dropping = [](const BridgeDiagnostics::Status& s) {
    return s.level == berth::dds::diag_level::kWarn && s.number("frames_dropped") > 0;
  };
  const auto t0 = std::chrono::steady_clock::now();
  int published = 0;
  while (!dropping(diag.latest()) && std::chrono::steady_clock::now() - t0 < 8s) {
    scans->publish(scan);
    ++published;

    std::this_thread::sleep_for(1ms);
  }
  const auto during = diag.latest();
  const double publish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(dropping(during)) << published << " scans in " << publish_s << " s; last status: " << describe(during)
                                << "\n--- bridge ---\n" << procs.log(fox) << "--- client ---\n" << procs.log(stalled);
  EXPECT_NE(procs.log(stalled).find("stalled"), std::string::npos) << procs.log(stalled);
  EXPECT_EQ(during.message, "dropping frames (a client reads too slowly)");
  EXPECT_GT(during.number("samples_in"), 0u) << describe(during);
  EXPECT_EQ(during.number("clients"), 1u) << "the stalled client is still connected: " << describe(during);
  EXPECT_TRUE(procs.running(stalled)) << procs.log(stalled);

  // The scans stop: no new drops, the status is OK again and the counter stays.
  const auto after = diag.waitFor([](const auto& s) { return s.level == berth::dds::diag_level::kOk; }, 5s);
  EXPECT_EQ(after.level, berth::dds::diag_level::kOk) << describe(after);
  EXPECT_GE(after.number("frames_dropped"), during.number("frames_dropped")) << describe(after);
  std::cout << published << " scans in " << publish_s << " s; while dropping: " << describe(during)
            << "\nafter: " << describe(after) << "\n";

  procs.signal(fox, SIGTERM);
  EXPECT_EQ(procs.waitExit(fox, 10s).value_or(-1), 0) << procs.log(fox);
  const std::string total = foxMatch(procs.log(fox), "frames sent, ([0-9]+) dropped");
  EXPECT_GE(std::stoull(total.empty() ? "0" : total), after.number("frames_dropped") + after.number("samples_dropped"))
      << procs.log(fox);
}
