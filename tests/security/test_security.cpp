// DDS-Security end to end (label `reliability`): with the CA, identities, governance and
// permissions of launch_scripts/make_security.sh,
//   - a participant without a certificate sees no data and cannot inject thrust;
//   - a participant with a valid certificate but no permission for /cmd_thrust cannot write it;
//   - only the operator (and test) identity may write the emergency stop /estop;
//   - the secure pipeline (sim + perception + mppi) docks.
// Every negative check has a positive control in the same run (an authorised peer does get
// through), so a broken set-up cannot pass by silence.
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <unistd.h>

using namespace berth::testing;
using namespace std::chrono_literals;

namespace {

std::string g_sec_dir;
std::string g_material_error;  // empty once the material is made

std::vector<std::string> secureEnv(const std::string& identity = "") {
  std::vector<std::string> env = {"BERTH_SECURITY_DIR=" + g_sec_dir};
  if (!identity.empty()) env.push_back("BERTH_SECURITY_IDENTITY=" + identity);
  return env;
}

/// The number after `prefix` on the probe's report line, -1 if absent.
int reported(const std::string& log, const std::string& prefix) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex(prefix + " (-?[0-9]+)"))) return -1;
  return std::stoi(m[1]);
}

class Security : public ::testing::Test {
 protected:
  // ctest runs each test as its own process, several at once: each makes its own material (one
  // shared folder was rewritten by a parallel test while another read it, and the failed set-up
  // made gtest report the tests as skipped, which ctest does not count as a failure).
  static void SetUpTestSuite() {
    ::unsetenv("BERTH_SECURITY_DIR");
    ::unsetenv("BERTH_SECURITY_IDENTITY");
    g_sec_dir = testOutputDir("security_material_" + std::to_string(::getpid()));
    const std::string cmd = std::string("bash ") + BERTH_SOURCE_DIR + "/launch_scripts/make_security.sh '" + g_sec_dir +
                            "' --force >'" + g_sec_dir + "/make_security.log' 2>&1";
    g_material_error = std::system(cmd.c_str()) == 0 ? "" : "make_security.sh failed, see " + g_sec_dir + "/make_security.log";
  }
  static void TearDownTestSuite() {
    // Kept after a failure, for its logs and certificates.
    if (::testing::UnitTest::GetInstance()->failed_test_count() == 0) std::filesystem::remove_all(g_sec_dir);
  }
  void SetUp() override {
    // A failure here fails the test (a fatal failure in SetUpTestSuite would only skip it).
    ASSERT_TRUE(g_material_error.empty()) << g_material_error;
  }
  static std::vector<std::string> probe(const std::string& d, const std::string& node, const std::string& mode,
                                        double seconds, const std::string& tag = "") {
    std::vector<std::string> a = {"berth_sec_probe", "--domain", d, "--node", node, "--mode", mode,
                                  "--seconds", std::to_string(seconds)};
    if (!tag.empty()) a.insert(a.end(), {"--tag", tag});
    return a;
  }
};

TEST_F(Security, ParticipantWithoutCertificateSeesNoData) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("security_no_cert_reader"));
  const int plain = procs.start("plain_listener", probe(d, "berth_intruder", "listen-scan", 6));
  const int authed = procs.start("secure_listener", probe(d, "berth_test", "listen-scan", 6), secureEnv());
  ASSERT_TRUE(procs.waitForLog(authed, "ready", 20s)) << procs.log(authed);
  ASSERT_TRUE(procs.waitForLog(plain, "ready", 20s)) << procs.log(plain);
  const int writer = procs.start("secure_scan_writer", probe(d, "berth_sim", "write-scan", 7), secureEnv());
  ASSERT_EQ(procs.waitExit(plain, 30s).value_or(-1), 0) << procs.log(plain);
  ASSERT_EQ(procs.waitExit(authed, 30s).value_or(-1), 0) << procs.log(authed);
  ASSERT_EQ(procs.waitExit(writer, 30s).value_or(-1), 0) << procs.log(writer);
  EXPECT_NE(procs.log(writer).find("DDS-Security on"), std::string::npos) << procs.log(writer);
  EXPECT_GT(reported(procs.log(authed), "received scan"), 20) << "positive control:\n" << procs.log(authed);
  EXPECT_EQ(reported(procs.log(plain), "received scan"), 0) << procs.log(plain);
}

TEST_F(Security, ParticipantWithoutCertificateCannotInjectThrust) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("security_no_cert_writer"));
  // The listener is the simulator's identity: the one that consumes /cmd_thrust.
  const int sim = procs.start("secure_thrust_listener", probe(d, "berth_sim", "listen-thrust", 7), secureEnv());
  ASSERT_TRUE(procs.waitForLog(sim, "ready", 20s)) << procs.log(sim);
  const int intruder = procs.start("plain_writer", probe(d, "berth_intruder", "write-thrust", 6, "intruder"));
  const int mppi =
      procs.start("secure_mppi_writer", probe(d, "berth_mppi", "write-thrust", 6, "mppi"), secureEnv());
  ASSERT_EQ(procs.waitExit(sim, 30s).value_or(-1), 0) << procs.log(sim);
  ASSERT_EQ(procs.waitExit(intruder, 30s).value_or(-1), 0) << procs.log(intruder);
  ASSERT_EQ(procs.waitExit(mppi, 30s).value_or(-1), 0) << procs.log(mppi);
  EXPECT_GT(reported(procs.log(sim), "received thrust mppi"), 20) << "positive control:\n" << procs.log(sim);
  EXPECT_EQ(reported(procs.log(sim), "received thrust intruder"), -1) << procs.log(sim);
  EXPECT_EQ(reported(procs.log(intruder), "matched"), 0) << procs.log(intruder);
}

TEST_F(Security, CertifiedParticipantWithoutPermissionCannotWriteThrust) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("security_no_permission"));
  const int sim = procs.start("secure_thrust_listener", probe(d, "berth_sim", "listen-thrust", 6), secureEnv());
  ASSERT_TRUE(procs.waitForLog(sim, "ready", 20s)) << procs.log(sim);
  // berth_test holds a valid certificate of the same CA but may publish only rt/berth_test/*;
  // also the perception (a legitimate component) must not command thrust.
  const int test_id = procs.start("berth_test_writer", probe(d, "berth_test", "write-thrust", 5, "berth_test"),
                                  secureEnv());
  const int perc_id = procs.start("perception_writer",
                                  probe(d, "berth_perception", "write-thrust", 5, "perception"), secureEnv());
  const int mppi =
      procs.start("secure_mppi_writer", probe(d, "berth_mppi", "write-thrust", 5, "mppi"), secureEnv());
  ASSERT_EQ(procs.waitExit(sim, 30s).value_or(-1), 0) << procs.log(sim);
  for (int w : {test_id, perc_id}) {
    const auto rc = procs.waitExit(w, 30s);
    ASSERT_TRUE(rc.has_value());
    // Fast DDS's Access-Permissions plugin refuses the DataWriter at creation (exit 3); were it
    // created, its samples must still never arrive (checked below).
    EXPECT_TRUE(*rc == 3 || *rc == 0) << procs.log(w);
    if (*rc == 3) {
      EXPECT_NE(procs.log(w).find("create failed"), std::string::npos) << procs.log(w);
    }
  }
  ASSERT_EQ(procs.waitExit(mppi, 30s).value_or(-1), 0) << procs.log(mppi);
  EXPECT_GT(reported(procs.log(sim), "received thrust mppi"), 20) << "positive control:\n" << procs.log(sim);
  EXPECT_EQ(reported(procs.log(sim), "received thrust berth_test"), -1) << procs.log(sim);
  EXPECT_EQ(reported(procs.log(sim), "received thrust perception"), -1) << procs.log(sim);
}

// /estop: the operator's station (berth_operator) may engage the stop that berth_sim and
// berth_mppi obey; a component that has no business stopping the boat (berth_perception) and a
// participant without a certificate may not release it. The operator writes `true`, the others
// `false`: the listener (berth_sim's identity) must see only `true`.
TEST_F(Security, OnlyTheOperatorIdentityCanWriteTheEstop) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("security_estop"));
  const int sim = procs.start("secure_estop_listener", probe(d, "berth_sim", "listen-estop", 7), secureEnv());
  ASSERT_TRUE(procs.waitForLog(sim, "ready", 20s)) << procs.log(sim);
  const int intruder = procs.start("plain_writer", probe(d, "berth_intruder", "write-estop", 6, "false"));
  const int perc = procs.start("perception_writer", probe(d, "berth_perception", "write-estop", 6, "false"),
                               secureEnv());
  const int op = procs.start("operator_writer", probe(d, "berth_operator", "write-estop", 6, "true"), secureEnv());
  ASSERT_EQ(procs.waitExit(sim, 30s).value_or(-1), 0) << procs.log(sim);
  ASSERT_EQ(procs.waitExit(intruder, 30s).value_or(-1), 0) << procs.log(intruder);
  const auto perc_rc = procs.waitExit(perc, 30s);
  ASSERT_TRUE(perc_rc.has_value());
  EXPECT_TRUE(*perc_rc == 3 || *perc_rc == 0) << procs.log(perc);  // refused at creation, or never delivered
  ASSERT_EQ(procs.waitExit(op, 30s).value_or(-1), 0) << procs.log(op);
  EXPECT_GT(reported(procs.log(sim), "received estop true"), 20) << "positive control:\n" << procs.log(sim)
                                                                 << procs.log(op);
  EXPECT_EQ(reported(procs.log(sim), "received estop false"), 0) << procs.log(sim);
  EXPECT_EQ(reported(procs.log(intruder), "matched"), 0) << procs.log(intruder);
}

TEST_F(Security, SecurePipelineDocksFront) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("security_docking"));
  const std::string out = procs.logDir() + "/run";
  const int perc = procs.start("perception", {"berth_perception", "--domain", d, "--out", out}, secureEnv());
  const int mppi = procs.start("mppi", {"berth_mppi", "--domain", d}, secureEnv());
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--out", out, "--scenario", "front", "--seed", "1",
                                      "--param", "linger_s=0"},
                              secureEnv());
  const int rc = procs.waitExit(sim, 240s).value_or(-1);
  procs.stopAll();
  for (int i : {perc, mppi, sim}) {
    EXPECT_NE(procs.log(i).find("DDS-Security on"), std::string::npos) << procs.log(i);
  }
  std::ifstream in(out + "/result.json");
  std::stringstream s;
  s << in.rdbuf();
  ASSERT_EQ(rc, 0) << procs.log(sim) << "\n--- perception\n" << procs.log(perc) << "\n--- mppi\n" << procs.log(mppi);
  EXPECT_NE(s.str().find("\"outcome\":\"docked\""), std::string::npos) << s.str();
}

}  // namespace
