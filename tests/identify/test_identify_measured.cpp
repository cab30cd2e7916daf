// Identification from measured thrust (issue #17: "or a measured-thrust topic when the drive
// reports one"): recordings made here as berth_sim makes them (the core vessel model, RK4 at
// 0.01 s, the thruster lag; commands and the drives' berth_msgs/msg/ThrusterStatus at 10 Hz,
// odometry at 50 Hz), the ThrusterStatus CDR decoder, and berth_identify --thrust-topic on a bag.
#include "berth/core/cdr_reader.hpp"
#include "berth/core/rng.hpp"
#include "berth/identify/excitation.hpp"
#include "berth/identify/identify.hpp"
#include "berth/identify/recording.hpp"
#include "cdr_out.hpp"
#include "test_vessels.hpp"
#include "berth/record/bag.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace bi = berth::identify;
namespace fs = std::filesystem;
using berth::ThrusterLayout;
using berth::Thrusts;
using berth::VesselParams;
using berth::VesselState;
using berth::identify_test::CdrOut;
using berth::identify_test::layoutWithLag;
using berth::identify_test::relErr;
using berth::identify_test::userVessel;

namespace {

// A drive fault: thruster `j` delivers `value` N whatever its command over [from, to) s.
struct Fault {
  int j = -1;
  double from = 0.0, to = 0.0, value = 0.0;
  std::uint8_t code = bi::kFaultStuckZero;
};

struct Recorded {
  bi::Recording commanded;                  ///< odometry + the commands (the lag's input)
  bi::Recording measured;                   ///< odometry + the delivered thrust (ThrusterStatus.actual)
  std::vector<bi::ThrusterStatusSample> status;  ///< the drives' reports, as berth_sim publishes them
};

// The excitation in closed loop, as berth_sim + berth_excite run it; each 0.1 s the drives report
// (the thrust delivered at that instant), then the new command is applied.
Recorded record(const VesselParams& vessel, const ThrusterLayout& layout, double seconds, std::uint64_t seed = 7,
                const std::vector<Fault>& faults = {}) {
  bi::ExcitationConfig ec;
  ec.seed = seed;
  bi::Excitation ex(ec, layout);
  Recorded out;
  out.measured.measured_thrust = true;
  VesselState s{0, 0, 0, 0, 0, 0};
  Thrusts actual{}, cmd{};
  const double dt = 0.01;
  for (int k = 0; k <= static_cast<int>(seconds / dt + 0.5); ++k) {
    const double t = k * dt;
    bi::ThrusterStatusSample st;
    for (const auto& f : faults) {
      if (t >= f.from && t < f.to) {
        actual[static_cast<std::size_t>(f.j)] = f.value;
        st.fault[static_cast<std::size_t>(f.j)] = f.code;
        st.fault_time[static_cast<std::size_t>(f.j)] = f.from;
      }
    }
    if (k % 10 == 0) {
      st.t = t;
      st.commanded = cmd;
      st.actual = actual;
      for (std::size_t j = 0; j < st.fault.size(); ++j) {
        if (st.fault[j] == bi::kFaultNone) st.fault_time[j] = -1.0;
      }
      out.status.push_back(st);
      out.measured.commands.push_back({t, actual});
      out.measured.drive_commands.push_back(cmd);  // what the drives executed up to t
      cmd = ex.command(t, s);
      out.commanded.commands.push_back({t, cmd});
    }
    if (k % 2 == 0) {
      out.commanded.odom.push_back({t, s.u, s.v, s.r});
      out.measured.odom.push_back({t, s.u, s.v, s.r});
    }
    layout.updateActual(actual, cmd, dt);
    for (const auto& f : faults) {
      if (t + dt >= f.from && t + dt < f.to) actual[static_cast<std::size_t>(f.j)] = f.value;
    }
    berth::vesselStepRk4(vessel, s, layout.toBodyForce(actual), dt);
  }
  return out;
}


// The largest relative error of the nine vessel parameters (the time constant is not identified).
double worstVesselError(const bi::IdentifyResult& r, const VesselParams& v, std::string* which = nullptr) {
  const double truth[9] = {v.m11, v.m22, v.m33, v.d11, v.d22, v.d33, v.d11q, v.d22q, v.d33q};
  double worst = 0.0;
  for (int i = 0; i < 9; ++i) {
    const double e = relErr(r.value[static_cast<std::size_t>(i)], truth[i]);
    if (e > worst && which) *which = bi::kParameterNames[static_cast<std::size_t>(i)];
    worst = std::max(worst, e);
  }
  return worst;
}

void expectVesselWithin(const bi::IdentifyResult& r, const VesselParams& v, double tol) {
  const double truth[9] = {v.m11, v.m22, v.m33, v.d11, v.d22, v.d33, v.d11q, v.d22q, v.d33q};
  berth::identify_test::expectParametersWithin(r, truth, 9, tol);
}

}  // namespace

// Measured thrust, no noise: every vessel parameter within 5 %; the time constant is not
// identified (held at IdentifyOptions::initial_time_constant, not fitted, standard deviation 0).
TEST(IdentifyMeasuredThrust, EveryParameterWithinFivePercentWithoutNoise) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(v, layout, 120.0);
  bi::IdentifyOptions opt;
  opt.initial_time_constant = 0.2;  // the user's value: kept, not fitted
  const auto r = bi::identifyVessel(rec.measured, layout, opt);
  expectVesselWithin(r, v, 0.05);
  std::string worst;
  std::cout << "measured thrust, no noise: worst vessel error " << 100.0 * worstVesselError(r, v, &worst) << " % ("
            << worst << ")\n";
  EXPECT_TRUE(r.measured_thrust);
  EXPECT_FALSE(r.fitted[9]);
  EXPECT_DOUBLE_EQ(r.time_constant, 0.2);
  EXPECT_EQ(r.stddev[9], 0.0);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(std::isfinite(r.stddev[static_cast<std::size_t>(i)])) << i;
  EXPECT_LT(r.free_run.u, 0.01);
  EXPECT_LT(r.free_run.v, 0.01);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  const std::string report = bi::reportText(r);
  EXPECT_NE(report.find("thrust input: measured"), std::string::npos) << report;
  EXPECT_NE(report.find("time_constant not identified: held at 0.2 s"), std::string::npos) << report;
  EXPECT_NE(bi::reportJson(r).find("\"thrust_input\":\"measured\""), std::string::npos) << bi::reportJson(r);
}

// Drives that report faults (the bow thruster stuck at zero for 30 s, the port surge thruster
// jammed at 3 N for 15 s): what they report is what they delivered, so those samples are used as
// measured thrust and the fit stays within 5 %. The commands through the lag (the default input)
// do not know the faults: their fit of the same recording is worse.
TEST(IdentifyMeasuredThrust, FaultReportingDrivesDoNotCorruptTheFit) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  const std::vector<Fault> faults = {{2, 30.0, 60.0, 0.0, bi::kFaultStuckZero},
                                     {1, 70.0, 85.0, 3.0, bi::kFaultStuckValue}};
  const auto rec = record(v, layout, 120.0, 7, faults);
  std::size_t faulted = 0;
  for (const auto& s : rec.status) faulted += s.fault[2] != bi::kFaultNone || s.fault[1] != bi::kFaultNone;
  ASSERT_GT(faulted, 400u) << "the recording has the faults";
  const auto r = bi::identifyVessel(rec.measured, layout);
  expectVesselWithin(r, v, 0.05);
  std::string worst_commanded;
  double commanded_error = 1e9;
  try {
    commanded_error = worstVesselError(bi::identifyVessel(rec.commanded, layout), v, &worst_commanded);
  } catch (const bi::InsufficientData&) {
  }
  EXPECT_GT(commanded_error, worstVesselError(r, v)) << "the commands through the lag should fit the faults worse";
  std::cout << "with faults: worst vessel error measured " << 100.0 * worstVesselError(r, v)
            << " %, commanded " << 100.0 * commanded_error << " % (" << worst_commanded << ")\n";
}

TEST(IdentifyMeasuredThrust, RefusesARecordingWithoutMeasuredThrust) {
  const auto layout = layoutWithLag(0.15);
  auto rec = record(userVessel(), layout, 40.0).measured;
  rec.commands.clear();
  try {
    bi::identifyVessel(rec, layout);
    FAIL();
  } catch (const bi::InsufficientData& e) {
    EXPECT_NE(std::string(e.what()).find("no measured thrust samples"), std::string::npos) << e.what();
  }
}

// --- the ThrusterStatus CDR decoder --------------------------------------------------------------

namespace {


// berth_msgs/msg/ThrusterStatus as idl/berth_msgs/msg/ThrusterStatus.idl lays it out, for a drive
// of `n` thrusters (4: the type; others: what a drive with another count would send).
std::vector<std::uint8_t> statusCdr(const bi::ThrusterStatusSample& s, std::size_t n = 4) {
  CdrOut o;
  o.stamp(s.t);
  o.str("base_link");
  for (std::size_t j = 0; j < n; ++j) o.put<double>(j < 4 ? s.commanded[j] : 0.0);
  for (std::size_t j = 0; j < n; ++j) o.put<double>(j < 4 ? s.actual[j] : 0.0);
  for (std::size_t j = 0; j < n; ++j) o.put<std::uint8_t>(j < 4 ? s.fault[j] : std::uint8_t{0});
  for (std::size_t j = 0; j < n; ++j) o.put<double>(j < s.fault_time.size() ? s.fault_time[j] : -1.0);
  return o.b;
}

std::vector<std::uint8_t> odometryCdr(const bi::VelocitySample& s) {
  CdrOut o;
  o.stamp(s.t);
  o.str("map");
  o.str("base_link");
  for (int i = 0; i < 7 + 36; ++i) o.put<double>(0.0);
  for (double x : {s.u, s.v, 0.0, 0.0, 0.0, s.r}) o.put<double>(x);
  for (int i = 0; i < 36; ++i) o.put<double>(0.0);
  return o.b;
}

bi::ThrusterStatusSample aStatus() {
  bi::ThrusterStatusSample s;
  s.t = 42.25;
  s.commanded = {1.5, -2.0, 3.25, -4.5};
  s.actual = {1.25, 0.0, 3.0, 2.5};
  s.fault = {bi::kFaultNone, bi::kFaultStuckZero, bi::kFaultNone, bi::kFaultStuckValue};
  s.fault_time = {-1.0, 40.0, -1.0, 41.5};
  return s;
}

std::string decodeError(const std::vector<std::uint8_t>& b, std::size_t size) {
  try {
    bi::decodeThrusterStatusCdr(b.data(), size);
  } catch (const berth::CdrDecodeError& e) {
    return e.what();
  }
  return "(decoded)";
}

}  // namespace

// A hand-built sample (the test links no DDS type) read back field by field.
TEST(IdentifyMeasuredThrust, DecodesThrusterStatusFieldByField) {
  const auto want = aStatus();
  const auto b = statusCdr(want);
  ASSERT_EQ(b.size(), 4u + 8 + 4 + 10 + 2 + 32 + 32 + 4 + 4 + 32) << "the layout of ThrusterStatus.idl";
  const auto got = bi::decodeThrusterStatusCdr(b.data(), b.size());
  EXPECT_DOUBLE_EQ(got.t, 42.25);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_DOUBLE_EQ(got.commanded[j], want.commanded[j]) << j;
    EXPECT_DOUBLE_EQ(got.actual[j], want.actual[j]) << j;
    EXPECT_EQ(got.fault[j], want.fault[j]) << j;
    EXPECT_DOUBLE_EQ(got.fault_time[j], want.fault_time[j]) << j;
  }
}

TEST(IdentifyMeasuredThrust, RefusesBrokenThrusterStatusNamingTheField) {
  const auto b = statusCdr(aStatus());
  const std::size_t commanded = 4 + 8 + 4 + 10 + 2;  // where commanded[0] begins
  const std::pair<std::size_t, const char*> cuts[] = {
      {10, "header.stamp"}, {commanded + 20, "commanded"}, {commanded + 40, "actual"},
      {commanded + 66, "fault"}, {b.size() - 1, "fault_time"}};
  for (const auto& [size, field] : cuts) {
    const std::string e = decodeError(b, size);
    EXPECT_NE(e.find(std::string("berth_msgs/msg/ThrusterStatus CDR: field ") + field), std::string::npos)
        << size << ": " << e;
    EXPECT_NE(e.find("but the sample ends"), std::string::npos) << e;
  }
  // Another number of thrusters: 3 ends too soon, 6 leaves bytes after fault_time.
  auto s = aStatus();
  s.actual = {1.0, 2.0, 3.0, 4.0};  // whole numbers: their low bytes read as valid fault codes
  const auto three = statusCdr(s, 3);
  EXPECT_NE(decodeError(three, three.size()).find("but the sample ends"), std::string::npos)
      << decodeError(three, three.size());
  const auto six = statusCdr(s, 6);
  const std::string e6 = decodeError(six, six.size());
  EXPECT_TRUE(e6.find("a drive reporting another number of thrusters") != std::string::npos ||
              e6.find("field fault at byte") != std::string::npos)
      << e6;
  s = aStatus();
  s.fault[2] = 7;
  const auto bad_code = statusCdr(s);
  EXPECT_NE(decodeError(bad_code, bad_code.size()).find("field fault at byte"), std::string::npos);
  EXPECT_NE(decodeError(bad_code, bad_code.size()).find("got 7"), std::string::npos);
  s = aStatus();
  s.actual[1] = std::nan("");
  const auto nan = statusCdr(s);
  EXPECT_NE(decodeError(nan, nan.size()).find("field actual at byte"), std::string::npos);
  auto padded = statusCdr(aStatus());
  padded.insert(padded.end(), {0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_NE(decodeError(padded, padded.size()).find("another number of thrusters"), std::string::npos)
      << decodeError(padded, padded.size());
}

// --- berth_identify --thrust-topic on a bag -------------------------------------------------------

namespace {

struct ToolRun {
  int code;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

ToolRun identifyTool(const fs::path& dir, const std::string& args) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string(BERTH_IDENTIFY_EXE) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(out), slurp(err)};
}

// A bag as berth_record writes it from berth_sim: /odom and /thruster_status; `broken` > 0 cuts
// that status sample short.
void writeBag(const fs::path& bag, const Recorded& rec, std::size_t broken = 0) {
  berth::record::BagWriter w(bag.string());
  const auto odom_id = w.addTopic({0, "/odom", "nav_msgs/msg/Odometry", "cdr", ""});
  const auto status_id = w.addTopic({0, "/thruster_status", "berth_msgs/msg/ThrusterStatus", "cdr", ""});
  std::size_t k = 0;
  for (std::size_t i = 0; i < rec.measured.odom.size(); ++i) {
    const auto& o = rec.measured.odom[i];
    if (k < rec.status.size() && rec.status[k].t <= o.t) {
      const auto b = statusCdr(rec.status[k]);
      const auto ns = static_cast<std::int64_t>(std::llround(rec.status[k].t * 1e9));
      w.write(status_id, ns, b.data(), k == broken && broken > 0 ? b.size() - 9 : b.size());
      ++k;
    }
    const auto b = odometryCdr(o);
    w.write(odom_id, static_cast<std::int64_t>(std::llround(o.t * 1e9)) + 1, b.data(), b.size());
  }
  w.close();
}

}  // namespace

// The tool on a bag of /odom and /thruster_status (no /cmd_thrust): fits to the delivered thrust,
// says the time constant is not identified and writes the thruster layout's (Berth's 0.05 s);
// a missing or mistyped topic and a broken sample are exit 2, naming the topic and what was expected.
TEST(IdentifyMeasuredThrust, ToolFitsToTheThrustTopicAndRefusesWhatItCannotRead) {
  const fs::path dir = fs::path(::testing::TempDir()) / "berth_identify_thrust_topic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto v = userVessel();
  const auto rec = record(v, layoutWithLag(0.15), 90.0, 3, {{3, 20.0, 35.0, 0.0, bi::kFaultStuckZero}});
  writeBag(dir / "bag", rec);
  ToolRun r = identifyTool(dir, "--bag " + (dir / "bag").string() + " --out " + (dir / "fit").string() +
                                    " --thrust-topic /thruster_status");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("measured thrust samples (/thruster_status)"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("time_constant not identified: held at 0.05 s"), std::string::npos) << r.out;
  std::size_t faulted = 0;
  for (const auto& s : rec.status) faulted += s.fault[3] != bi::kFaultNone;
  EXPECT_NE(r.out.find("note: thruster t3 reported a fault in " + std::to_string(faulted) + " samples"),
            std::string::npos) << r.out;
  const std::string sim = slurp(dir / "fit" / "identified_sim.yaml");
  EXPECT_NE(sim.find("time_constant: 0.05\n"), std::string::npos) << sim;
  const std::pair<const char*, double> truth[] = {{"m11", v.m11},   {"m22", v.m22},   {"m33", v.m33},
                                                  {"d11", v.d11},   {"d22", v.d22},   {"d33", v.d33},
                                                  {"d11q", v.d11q}, {"d22q", v.d22q}, {"d33q", v.d33q}};
  for (const auto& [key, want] : truth) {
    const auto at = sim.find(std::string(key) + ": ");
    ASSERT_NE(at, std::string::npos) << key << "\n" << sim;
    EXPECT_LT(relErr(std::stod(sim.substr(at + std::string(key).size() + 2)), want), 0.05) << key << "\n" << sim;
  }

  r = identifyTool(dir, "--bag " + (dir / "bag").string() + " --out " + (dir / "x").string() +
                            " --thrust-topic /drive_status");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no topic /drive_status (berth_msgs/msg/ThrusterStatus) in the bag (--thrust-topic)"),
            std::string::npos) << r.err;
  r = identifyTool(dir, "--bag " + (dir / "bag").string() + " --out " + (dir / "x").string() + " --thrust-topic /odom");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("topic /odom is nav_msgs/msg/Odometry, expected berth_msgs/msg/ThrusterStatus (--thrust-topic)"),
            std::string::npos) << r.err;
  r = identifyTool(dir, "--bag " + (dir / "bag").string() + " --out " + (dir / "x").string());
  EXPECT_EQ(r.code, 2) << "without --thrust-topic the commands are needed";
  EXPECT_NE(r.err.find("no topic /cmd_thrust (berth_msgs/msg/ThrustCommand) in the bag (--cmd-topic)"),
            std::string::npos) << r.err;
  writeBag(dir / "broken", rec, 100);
  r = identifyTool(dir, "--bag " + (dir / "broken").string() + " --out " + (dir / "x").string() +
                            " --thrust-topic /thruster_status");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("(/thruster_status): berth_msgs/msg/ThrusterStatus CDR: field fault_time"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "x")) << "nothing is written on a refusal";
}
