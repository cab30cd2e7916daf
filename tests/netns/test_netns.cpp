// Several hosts (label `reliability`): the simulator on one "host", perception + controller on
// another, each a Linux network namespace, joined by a veth pair (10.200.K.1 <-> 10.200.K.2).
// Every participant runs with BERTH_DDS_TRANSPORT=udp (no shared memory: SHM would bypass the
// network, both namespaces share /dev/shm), so all DDS traffic crosses the veth — checked
// with the veth's byte counters. Discovery:
//   - through a Fast DDS discovery server (fast-discovery-server, started directly and stopped
//     by its pid) on the sim host, ROS_DISCOVERY_SERVER for every participant, and no
//     multicast route, so discovery can only work through the server;
//   - through SPDP multicast, with a multicast route (224.0.0.0/4) on each veth.
// The namespaces (and with them the veths) are deleted by a RAII guard, also on failure; stale
// ones of a killed run carry the pid in their name and are removed at the next start.
// Skips (GTEST_SKIP) where the machine forbids network namespaces (no root, no CAP_SYS_ADMIN).
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

using namespace berth::testing;
using namespace std::chrono_literals;

namespace {

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

std::string shOut(const std::string& cmd) {
  std::string out;
  if (FILE* f = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, f)) out += buf;
    ::pclose(f);
  }
  return out;
}

std::string ipTool() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) return p;
  }
  return "";
}

/// Two namespaces joined by a veth pair; deleted in the destructor.
class TwoHosts {
 public:
  explicit TwoHosts(bool multicast_route) {
    const int pid = static_cast<int>(::getpid());
    const int k = 1 + pid % 250;
    a_ = "berth-a-" + std::to_string(pid);
    b_ = "berth-b-" + std::to_string(pid);
    va_ = "bva" + std::to_string(pid);
    vb_ = "bvb" + std::to_string(pid);
    ip_a_ = "10.200." + std::to_string(k) + ".1";
    ip_b_ = "10.200." + std::to_string(k) + ".2";
    // Leftovers of killed runs: namespaces named berth-[ab]-PID whose PID is gone.
    for (std::istringstream in(shOut(ip_ + " netns list")); !in.eof();) {
      std::string name;
      in >> name;
      if ((name.rfind("berth-a-", 0) == 0 || name.rfind("berth-b-", 0) == 0) &&
          ::kill(std::atoi(name.c_str() + 8), 0) != 0) {
        sh(ip_ + " netns del " + name);
      }
    }
    const std::string s = ip_;
    const bool ok =
        sh(s + " netns add " + a_) == 0 && (created_ = true) && sh(s + " netns add " + b_) == 0 &&
        sh(s + " link add " + va_ + " type veth peer name " + vb_) == 0 &&
        sh(s + " link set " + va_ + " netns " + a_) == 0 && sh(s + " link set " + vb_ + " netns " + b_) == 0 &&
        sh(s + " -n " + a_ + " addr add " + ip_a_ + "/24 dev " + va_) == 0 &&
        sh(s + " -n " + b_ + " addr add " + ip_b_ + "/24 dev " + vb_) == 0 &&
        sh(s + " -n " + a_ + " link set lo up") == 0 && sh(s + " -n " + b_ + " link set lo up") == 0 &&
        sh(s + " -n " + a_ + " link set " + va_ + " up multicast on") == 0 &&
        sh(s + " -n " + b_ + " link set " + vb_ + " up multicast on") == 0 &&
        (!multicast_route || (sh(s + " -n " + a_ + " route add 224.0.0.0/4 dev " + va_) == 0 &&
                              sh(s + " -n " + b_ + " route add 224.0.0.0/4 dev " + vb_) == 0));
    ok_ = ok;
  }
  ~TwoHosts() {
    // Deleting a namespace destroys the veth end in it, and with it the pair.
    sh(ip_ + " netns del " + a_);
    sh(ip_ + " netns del " + b_);
    sh(ip_ + " link del " + va_);  // only if the move into the namespace failed
  }
  bool ok() const { return ok_; }
  bool created() const { return created_; }
  /// argv that runs `exe` (a name under binDir() or a path) inside namespace `ns`.
  std::vector<std::string> in(const std::string& ns, const std::string& exe, std::vector<std::string> args) const {
    std::vector<std::string> v = {ip_, "netns", "exec", ns, exe.find('/') == std::string::npos ? binDir() + "/" + exe : exe};
    v.insert(v.end(), args.begin(), args.end());
    return v;
  }
  /// RX bytes of the sim host's veth end.
  long long rxBytesA() const {
    const std::string out = shOut(ip_ + " netns exec " + a_ + " cat /sys/class/net/" + va_ + "/statistics/rx_bytes");
    return out.empty() ? -1 : std::atoll(out.c_str());
  }
  long long txBytesA() const {
    const std::string out = shOut(ip_ + " netns exec " + a_ + " cat /sys/class/net/" + va_ + "/statistics/tx_bytes");
    return out.empty() ? -1 : std::atoll(out.c_str());
  }
  std::string ip_ = ipTool();
  std::string a_, b_, va_, vb_, ip_a_, ip_b_;

 private:
  bool ok_ = false;
  bool created_ = false;
};

void runAcrossHosts(const std::string& name, bool discovery_server) {
  if (::geteuid() != 0) GTEST_SKIP() << "network namespaces need root (CAP_SYS_ADMIN, CAP_NET_ADMIN): skipped";
  TwoHosts hosts(/*multicast_route=*/!discovery_server);
  if (hosts.ip_.empty()) GTEST_SKIP() << "iproute2 (ip) is not installed: skipped";
  if (!hosts.created()) GTEST_SKIP() << "this machine forbids creating network namespaces (ip netns add failed): skipped";
  ASSERT_TRUE(hosts.ok()) << "could not set up the veth pair between " << hosts.a_ << " and " << hosts.b_;

  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir(name));
  const std::string out = procs.logDir() + "/run";
  std::vector<std::string> env = {"BERTH_DDS_TRANSPORT=udp"};
  if (discovery_server) {
    const std::string server = "/usr/bin/fast-discovery-server";
    if (::access(server.c_str(), X_OK) != 0) GTEST_SKIP() << "fast-discovery-server (fastdds-tools) missing: skipped";
    const int ds = procs.start("discovery_server", hosts.in(hosts.a_, "/usr/bin/stdbuf",
                                                          {"-oL", server, "-i", "0", "-l", hosts.ip_a_, "-p", "11811"}));
    ASSERT_TRUE(procs.waitForLog(ds, "Server is running", 20s)) << procs.log(ds);
    env.push_back("ROS_DISCOVERY_SERVER=" + hosts.ip_a_ + ":11811");
  } else {
    ::unsetenv("ROS_DISCOVERY_SERVER");
  }
  const long long rx0 = hosts.rxBytesA(), tx0 = hosts.txBytesA();
  const int perc = procs.start("perception", hosts.in(hosts.b_, "berth_perception", {"--domain", d, "--out", out}), env);
  const int mppi = procs.start("mppi", hosts.in(hosts.b_, "berth_mppi", {"--domain", d}), env);
  const int sim = procs.start("sim",
                              hosts.in(hosts.a_, "berth_sim",
                                       {"--domain", d, "--out", out, "--scenario", "front", "--seed", "1", "--param",
                                        "linger_s=0"}),
                              env);
  const int rc = procs.waitExit(sim, 240s).value_or(-1);
  const long long rx = hosts.rxBytesA() - rx0, tx = hosts.txBytesA() - tx0;
  procs.stopAll();
  std::ifstream in(out + "/result.json");
  std::stringstream s;
  s << in.rdbuf();
  ASSERT_EQ(rc, 0) << procs.log(sim) << "\n--- perception\n" << procs.log(perc) << "\n--- mppi\n" << procs.log(mppi);
  EXPECT_NE(s.str().find("\"outcome\":\"docked\""), std::string::npos) << s.str();
  // /scan (LaserScan, every 0.1 s sim time) leaves the sim host, /cmd_thrust and /dock/detection
  // come back: both directions of the veth carry far more than discovery alone.
  EXPECT_GT(tx, 200000) << "veth tx bytes of the sim host";
  EXPECT_GT(rx, 20000) << "veth rx bytes of the sim host";
  std::cout << "[ netns ] veth of the sim host: tx " << tx << " B, rx " << rx << " B" << std::endl;
}

TEST(SeveralHosts, DocksWithDiscoveryServerAcrossNamespaces) { runAcrossHosts("netns_discovery_server", true); }

TEST(SeveralHosts, DocksWithMulticastDiscoveryAcrossNamespaces) { runAcrossHosts("netns_multicast", false); }

}  // namespace
