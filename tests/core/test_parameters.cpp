#include "berth/core/cli.hpp"
#include "berth/core/parameters.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

using berth::params::ParameterError;
using berth::params::Parameters;

namespace {
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Parameters, DefaultsWhenNothingGiven) {
  Parameters p("node");
  EXPECT_EQ(p.declareInt("mppi.samples", 2048, 1, 65536, "samples"), 2048);
  EXPECT_DOUBLE_EQ(p.declareDouble("w", 1.5, 0, 10, "weight"), 1.5);
  EXPECT_TRUE(p.declareBool("flag", true, "a flag"));
  EXPECT_EQ(p.declareString("profile", "berth", {"berth", "paper"}, "profile"), "berth");
  EXPECT_NO_THROW(p.finalize());
}

TEST(Parameters, NestedMapsFlattenToDottedKeys) {
  Parameters p("berth_mppi");
  p.loadString("berth_mppi:\n  ros__parameters:\n    mppi:\n      samples: 512\n    critics:\n      goal: {weight: 2.5}\n    list: [1, 2, 3]\n",
               "test.yaml");
  EXPECT_EQ(p.declareInt("mppi.samples", 2048, 1, 65536, ""), 512);
  EXPECT_DOUBLE_EQ(p.declareDouble("critics.goal.weight", 1, 0, 10, ""), 2.5);
  EXPECT_EQ(p.declareDoubleList("list", {}, 3, 0, 5, ""), (std::vector<double>{1, 2, 3}));
  EXPECT_NO_THROW(p.finalize());
}

TEST(Parameters, OverrideBeatsFile) {
  Parameters p("n");
  p.loadString("n:\n  ros__parameters:\n    a: 1\n", "f.yaml");
  p.setOverride("a=7");
  EXPECT_EQ(p.declareInt("a", 0, 0, 10, ""), 7);
}

TEST(Parameters, UnknownKeyNamesFileAndKey) {
  Parameters p("n");
  p.loadString("n:\n  ros__parameters:\n    samplez: 1\n", "cfg/n.yaml");
  p.declareInt("samples", 1, 1, 10, "");
  const auto msg = errorOf([&] { p.finalize(); });
  EXPECT_NE(msg.find("cfg/n.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("samplez"), std::string::npos) << msg;
}

TEST(Parameters, WrongTypeAndRangeNameKeyValueExpected) {
  Parameters p("n");
  p.loadString("n:\n  ros__parameters:\n    samples: many\n    w: 99\n    s: maybe\n    b: perhaps\n    l: [1, 2]\n", "n.yaml");
  auto m1 = errorOf([&] { p.declareInt("samples", 1, 1, 10, ""); });
  EXPECT_NE(m1.find("n.yaml: parameter 'samples' = many: expected an integer in [1, 10]"), std::string::npos) << m1;
  auto m2 = errorOf([&] { p.declareDouble("w", 1, 0, 10, ""); });
  EXPECT_NE(m2.find("'w' = 99: expected a number in [0, 10]"), std::string::npos) << m2;
  auto m3 = errorOf([&] { p.declareString("s", "a", {"a", "b"}, ""); });
  EXPECT_NE(m3.find("expected one of a|b"), std::string::npos) << m3;
  auto m4 = errorOf([&] { p.declareBool("b", false, ""); });
  EXPECT_NE(m4.find("expected true or false"), std::string::npos) << m4;
  auto m5 = errorOf([&] { p.declareDoubleList("l", {}, 3, 0, 5, ""); });
  EXPECT_NE(m5.find("expected a list of 3 numbers"), std::string::npos) << m5;
}

TEST(Parameters, MalformedAndMissingFiles) {
  Parameters p("n");
  auto m1 = errorOf([&] { p.loadString("n: [unclosed\n", "bad.yaml"); });
  EXPECT_NE(m1.find("bad.yaml: malformed YAML at line"), std::string::npos) << m1;
  auto m2 = errorOf([&] { p.loadFile("/nonexistent/berth.yaml"); });
  EXPECT_NE(m2.find("/nonexistent/berth.yaml: cannot open"), std::string::npos) << m2;
  auto m3 = errorOf([&] { p.loadString("other:\n  ros__parameters: {}\n", "x.yaml"); });
  EXPECT_NE(m3.find("expected a top-level key 'n'"), std::string::npos) << m3;
  auto m4 = errorOf([&] { p.setOverride("novalue"); });
  EXPECT_NE(m4.find("expected KEY=VALUE"), std::string::npos) << m4;
}

TEST(Parameters, HelpListsDeclaredParameters) {
  Parameters p("n");
  p.declareDouble("mppi.lambda", 0.1, 1e-6, 100, "temperature");
  const auto h = p.help();
  EXPECT_NE(h.find("mppi.lambda (double, default 0.1, [1e-06, 100])"), std::string::npos) << h;
  EXPECT_NE(h.find("temperature"), std::string::npos);
}

TEST(CommandLine, ParsesAndRejects) {
  berth::cli::CommandLine cl("prog", "test");
  cl.addComponentFlags("x.yaml");
  cl.addOption("--start", "X,Y,PSI", "start");
  cl.addSwitch("--realtime", "rt");
  const char* argv[] = {"prog", "--param", "a=1", "--param=b=2", "--start", "1,2,3", "--realtime", "--domain", "7"};
  cl.parse(9, const_cast<char**>(argv));
  EXPECT_EQ(cl.values("--param"), (std::vector<std::string>{"a=1", "b=2"}));
  EXPECT_EQ(*cl.numbers("--start", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_TRUE(cl.has("--realtime"));
  EXPECT_EQ(berth::cli::resolveDomainId(cl), 7);

  berth::cli::CommandLine bad("prog", "test");
  bad.addComponentFlags("x.yaml");
  bad.addOption("--start", "X,Y,PSI", "start");
  const char* a2[] = {"prog", "--bogus"};
  EXPECT_THROW(bad.parse(2, const_cast<char**>(a2)), berth::cli::UsageError);
  const char* a3[] = {"prog", "--start", "1,2"};
  bad.parse(3, const_cast<char**>(a3));
  EXPECT_THROW(bad.numbers("--start", 3), berth::cli::UsageError);
  berth::cli::CommandLine d("prog", "t");
  d.addComponentFlags("x.yaml");
  const char* a4[] = {"prog", "--domain", "999"};
  d.parse(3, const_cast<char**>(a4));
  EXPECT_THROW(berth::cli::resolveDomainId(d), berth::cli::UsageError);
}

TEST(CommandLine, DomainFromEnvironment) {
  berth::cli::CommandLine cl("prog", "t");
  cl.addComponentFlags("x.yaml");
  const char* a[] = {"prog"};
  cl.parse(1, const_cast<char**>(a));
  setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(berth::cli::resolveDomainId(cl), 42);
  setenv("ROS_DOMAIN_ID", "forty", 1);
  EXPECT_THROW(berth::cli::resolveDomainId(cl), berth::cli::UsageError);
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(berth::cli::resolveDomainId(cl), 0);
}

TEST(Parameters, OddYamlStructuresBecomeParameterErrors) {
  // Found by fuzz_params: yaml-cpp accessors throw their own exceptions on these documents.
  for (const char* doc : {"n: 3\n", "n:\n  ros__parameters: 5\n", "n:\n  ros__parameters:\n    [a, b]: 1\n",
                          "n:\n  ros__paramtracker: {a: 1}\n"}) {
    Parameters p("n");
    const auto msg = errorOf([&] { p.loadString(doc, "odd.yaml"); });
    EXPECT_NE(msg.find("odd.yaml"), std::string::npos) << doc << " -> " << msg;
  }
}
