// Bad configuration and bad command lines, for every component executable (the real binaries)
// and for launch_scripts/run_docking.sh: each must stop with exit code 2 and a message naming
// the file (or flag), the key and what was expected — never start, never crash.
#include "reliability_harness.hpp"

#include <filesystem>
#include <fstream>

using namespace berth::testing;

namespace {

struct Case {
  std::string label;
  std::vector<std::string> args;
  std::vector<std::string> needles;  ///< every one must appear in the output
};

void runCases(const std::string& dir, const std::vector<Case>& cases) {
  ProcessGroup procs(testOutputDir(dir));
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const int p = procs.start("case" + std::to_string(i), cases[i].args, {"ROS_DOMAIN_ID=231"});
    const auto code = procs.waitExit(p, 30s);
    EXPECT_EQ(code.value_or(-1), 2) << cases[i].label << "\n" << procs.log(p);
    for (const auto& n : cases[i].needles) {
      EXPECT_NE(procs.log(p).find(n), std::string::npos) << cases[i].label << ": missing '" << n << "' in\n"
                                                         << procs.log(p);
    }
  }
}

std::string writeFile(const std::string& dir, const std::string& name, const std::string& text) {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

struct Component {
  std::string exe;     // executable and node name
  std::string section; // "group:\n      key: " prefix of a nested key
  std::string key;     // dotted key
  std::string in_range_expect;  // text of "expected ..." for a number
};

// One test per case per component: malformed YAML, unknown key, wrong type, out-of-range value,
// missing file.
void configCases(const Component& c) {
  const std::string dir = BERTH_TEST_OUT_DIR "/rel_config_files_" + c.exe;
  const std::string leaf = c.key.substr(c.key.find('.') + 1);
  const std::string group = c.key.substr(0, c.key.find('.'));
  auto file = [&](const std::string& name, const std::string& body) {
    return writeFile(dir, name, c.exe + ":\n  ros__parameters:\n" + body);
  };
  const std::string malformed = file("malformed.yaml", "    " + group + ":\n      " + leaf + ": [1, 2\n    other: {\n");
  const std::string unknown = file("unknown.yaml", "    " + group + ":\n      bogus_key: 1\n");
  const std::string wrong_type = file("wrong_type.yaml", "    " + group + ":\n      " + leaf + ": fast\n");
  const std::string out_of_range = file("out_of_range.yaml", "    " + group + ":\n      " + leaf + ": -5\n");
  const std::string missing = dir + "/does_not_exist.yaml";
  runCases("rel_config_" + c.exe,
           {
               {"malformed YAML", {c.exe, "--params-file", malformed}, {malformed + ": malformed YAML at line"}},
               {"unknown key",
                {c.exe, "--params-file", unknown},
                {unknown + ": unknown parameter(s) for node '" + c.exe + "': " + group + ".bogus_key",
                 "run with --help for the declared parameters"}},
               {"wrong type",
                {c.exe, "--params-file", wrong_type},
                {wrong_type + ": parameter '" + c.key + "' = fast: expected " + c.in_range_expect}},
               {"out of range",
                {c.exe, "--params-file", out_of_range},
                {out_of_range + ": parameter '" + c.key + "' = -5: expected " + c.in_range_expect}},
               {"missing file", {c.exe, "--params-file", missing}, {missing + ": cannot open parameter file"}},
               {"out of range on the command line",
                {c.exe, "--param", c.key + "=-5"},
                {"parameter '" + c.key + "' = -5: expected " + c.in_range_expect}},
               {"wrong type on the command line",
                {c.exe, "--param", c.key + "=[1, 2]"},
                {"parameter '" + c.key + "'", "expected " + c.in_range_expect}},
           });
}

const Component kSim{"berth_sim", "", "lockstep.timeout_s", "a number in [0.01, 600]"};
const Component kPerception{"berth_perception", "", "node.odom_wait_s", "a number in [0, 10]"};
const Component kMppi{"berth_mppi", "", "sync.max_future_s", "a number in [0, 3600]"};

// The command-line cases every component shares: usage text and exit 2.
std::vector<Case> commonCli(const std::string& exe) {
  const std::string usage = "Usage: " + exe + " [options]";
  return {
      {"unknown flag", {exe, "--frobnicate"}, {exe + ": unknown argument '--frobnicate'", usage}},
      {"bad domain number", {exe, "--domain", "abc"}, {"--domain 'abc': expected an integer in [0, 232]", usage}},
      {"domain out of range", {exe, "--domain", "900"}, {"--domain '900': expected an integer in [0, 232]", usage}},
      {"missing flag value", {exe, "--params-file"}, {"--params-file needs a value", usage}},
      {"malformed --param", {exe, "--param", "novalue"}, {"--param 'novalue': expected KEY=VALUE"}},
  };
}

}  // namespace

TEST(BadConfig, Sim) { configCases(kSim); }
TEST(BadConfig, Perception) { configCases(kPerception); }
TEST(BadConfig, Mppi) { configCases(kMppi); }

TEST(BadCommandLine, Sim) {
  auto cases = commonCli("berth_sim");
  const std::string usage = "Usage: berth_sim [options]";
  cases.push_back({"bad seed", {"berth_sim", "--seed", "x1"}, {"--seed 'x1': expected an integer", usage}});
  cases.push_back({"bad rate factor", {"berth_sim", "--rate-factor", "fast"}, {"--rate-factor 'fast': expected a number", usage}});
  cases.push_back({"rate factor out of range", {"berth_sim", "--rate-factor", "0"}, {"--rate-factor: expected a number in (0, 100]", usage}});
  cases.push_back({"bad start", {"berth_sim", "--start", "1,2,x"}, {"--start '1,2,x': expected 3 comma-separated numbers", usage}});
  cases.push_back({"bad scenario", {"berth_sim", "--scenario", "nowhere"}, {"--scenario nowhere: ", "unknown scenario 'nowhere'", usage}});
  cases.push_back({"start and scenario", {"berth_sim", "--start", "1,2,3", "--scenario", "front"}, {"give --start or --scenario, not both"}});
  cases.push_back({"bad ROS_DOMAIN_ID", {"/usr/bin/env", "ROS_DOMAIN_ID=zz", binDir() + "/berth_sim"}, {"ROS_DOMAIN_ID 'zz': expected an integer in [0, 232]"}});
  // World files (docs/worlds.md): a misspelt key and a world that does not exist.
  const std::string world = BERTH_TEST_OUT_DIR "/rel_cli_sim_world.yaml";
  std::ofstream(world) << "berths:\n  - {id: A, pose: [1, 2, 0], length: 4, widht: 3}\n";
  cases.push_back({"bad world file", {"berth_sim", "--param", "world.file=" + world}, {world + ": berths[0] (A): widht: expected one of the keys"}});
  cases.push_back({"no such world", {"berth_sim", "--param", "world.file=atlantis"}, {"worlds/atlantis.yaml: cannot open world file"}});
  runCases("rel_cli_sim", cases);
}

TEST(BadCommandLine, Perception) { runCases("rel_cli_perception", commonCli("berth_perception")); }

TEST(BadCommandLine, Mppi) {
  auto cases = commonCli("berth_mppi");
  cases.push_back({"bad true dock", {"berth_mppi", "--true-dock", "10,-5"},
                   {"--true-dock '10,-5': expected 3 comma-separated numbers", "Usage: berth_mppi [options]"}});
  runCases("rel_cli_mppi", cases);
}

TEST(BadCommandLine, RunDockingScript) {
  const std::string script = BERTH_SOURCE_DIR "/launch_scripts/run_docking.sh";
  const std::string usage = "run_docking.sh [--scenario";
  runCases("rel_cli_run_docking",
           {
               {"unknown flag", {script, "--no-build", "--frobnicate"}, {"unknown argument '--frobnicate'", usage}},
               {"bad seed", {script, "--no-build", "--seed", "x"}, {"--seed 'x': expected a non-negative integer"}},
               {"bad profile", {script, "--no-build", "--profile", "fast"}, {"--profile 'fast': expected berth or paper"}},
               {"bad disturbance", {script, "--no-build", "--disturbance", "storm"}, {"--disturbance 'storm': expected"}},
               {"bad world", {script, "--no-build", "--world", "mars"}, {"--world 'mars': no such world (expected one of clutter, marina, paper, or a world file's path)"}},
               {"bad start", {script, "--no-build", "--start", "1,2"}, {"--start '1,2': expected X,Y,PSI_DEG"}},
               {"bad domain", {script, "--no-build", "--domain", "999"}, {"--domain '999': expected an integer in [0, 232]"}},
               {"scenario and start", {script, "--no-build", "--scenario", "front", "--start", "1,2,3"}, {"give --scenario or --start, not both"}},
               // Not tested: `--seed` without a value exits 1 (bash ${2:?}), and an unknown
               // --scenario exits 1 after starting the components — see docs/reliability.md.
           });
}
