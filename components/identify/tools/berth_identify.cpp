// berth_identify: fits Berth's 3-DOF vessel model to a recording (docs/identification.md).
//   berth_identify --bag DIR --out DIR [--odom-topic /odom] [--cmd-topic /cmd_thrust]
//                  [--thrust-topic /thruster_status]
//                  [--truth SIM_PARAMS.yaml] [--params-file F] [--param thrusters.t0.x=...]
// Reads nav_msgs/msg/Odometry (body-frame twist) and berth_msgs/msg/ThrustCommand from a bag
// (MCAP or sqlite3, as berth_record or ros2 bag record write it), or with --thrust-topic the
// drives' berth_msgs/msg/ThrusterStatus, whose delivered thrust (actual) is then the model's
// input (no lag: the time constant is not identified, the files keep the layout's); the thruster
// geometry is the
// user's (`thrusters.t<i>.*` in this tool's parameters, the same keys as berth_sim's). Writes
// DIR/identified_sim.yaml (berth_sim), DIR/identified_mppi.yaml (berth_mppi), DIR/report.txt,
// DIR/identification.json and DIR/prediction.csv (measured and 5 s free-run predicted
// velocities, for plot_identification.py). Exit 2 when the bag cannot identify the model (a
// topic missing, too short, an axis not excited, a fit that fails or diverges), naming what is
// missing or what failed; nothing is written then.
#include "berth/core/cdr_reader.hpp"
#include "berth/core/component.hpp"
#include "berth/core/parameters.hpp"
#include "berth/core/vessel_config.hpp"
#include "berth/identify/identify.hpp"
#include "berth/identify/recording.hpp"
#include "berth/record/bag.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

namespace bi = berth::identify;
namespace br = berth::record;

namespace {

constexpr const char* kNode = "berth_identify";

struct Topics {
  std::string odom = "/odom", cmd = "/cmd_thrust";
  std::string thrust;  ///< a berth_msgs/msg/ThrusterStatus topic: its measured thrust is the input (--thrust-topic)
};

constexpr const char* kOdomType = "nav_msgs/msg/Odometry";
constexpr const char* kCmdType = "berth_msgs/msg/ThrustCommand";
constexpr const char* kStatusType = "berth_msgs/msg/ThrusterStatus";

// The id of topic `name` in the bag; a missing topic or one of another type names both.
std::int64_t topicId(const br::BagReader& bag, const std::string& dir, const std::string& name, const char* type,
                     const char* option) {
  for (const auto& t : bag.topics()) {
    if (t.name != name) continue;
    if (t.type != type) {
      throw bi::InsufficientData(dir + ": topic " + name + " is " + t.type + ", expected " + type + " (" + option +
                                 ")");
    }
    return t.id;
  }
  throw bi::InsufficientData(dir + ": no topic " + name + " (" + type + ") in the bag (" + option + ")");
}

struct BagData {
  bi::Recording rec;
  std::array<std::size_t, berth::kThrusterCount> faulted{};  ///< thrust samples with a fault, per thruster
};

// One thrust sample: a command, or with measured thrust the drives' delivered thrust (a sample
// where a drive reports a fault included: it is what the drive delivered).
void addThrustSample(BagData& d, const br::BagMessage& m) {
  auto& c = d.rec.commands;
  if (!d.rec.measured_thrust) {
    const auto s = bi::decodeThrustCommandCdr(m.data.data(), m.data.size());
    if (c.empty() || s.t >= c.back().t) c.push_back(s);
    return;
  }
  const auto s = bi::decodeThrusterStatusCdr(m.data.data(), m.data.size());
  if (!c.empty() && s.t <= c.back().t) return;  // a repeated or older report (a restart)
  c.push_back({s.t, s.actual});
  d.rec.drive_commands.push_back(s.commanded);
  for (std::size_t j = 0; j < s.fault.size(); ++j) d.faulted[j] += s.fault[j] != bi::kFaultNone;
}

BagData readBag(const std::string& dir, const Topics& names) {
  br::BagReader bag(dir);
  BagData d;
  d.rec.measured_thrust = !names.thrust.empty();
  const std::int64_t odom_id = topicId(bag, dir, names.odom, kOdomType, "--odom-topic");
  const std::int64_t thrust_id = d.rec.measured_thrust ? topicId(bag, dir, names.thrust, kStatusType, "--thrust-topic")
                                                       : topicId(bag, dir, names.cmd, kCmdType, "--cmd-topic");
  auto& rec = d.rec;
  std::size_t n = 0;
  for (const auto& m : bag.messages()) {
    ++n;
    try {
      if (m.topic_id == odom_id) {
        const auto s = bi::decodeOdometryTwistCdr(m.data.data(), m.data.size());
        // Odometry must move forward in time; a repeated or older stamp (a restart) is skipped.
        if (rec.odom.empty() || s.t > rec.odom.back().t) rec.odom.push_back(s);
      } else if (m.topic_id == thrust_id) {
        addThrustSample(d, m);
      }
    } catch (const berth::CdrDecodeError& e) {
      const std::string& topic = m.topic_id == odom_id ? names.odom : d.rec.measured_thrust ? names.thrust : names.cmd;
      throw bi::InsufficientData(dir + ": message " + std::to_string(n) + " (" + topic + "): " + e.what());
    }
  }
  // Commands answer odometry; keep the odometry the commands (the thrust samples) cover.
  if (!rec.commands.empty()) {
    const double first = rec.commands.front().t;
    rec.odom.erase(rec.odom.begin(), std::find_if(rec.odom.begin(), rec.odom.end(),
                                                  [&](const bi::VelocitySample& s) { return s.t >= first; }));
  }
  return d;
}

// With measured thrust: the time constant is not identified; the files keep the layout's (the
// user's thrusters.t<i>.time_constant, or --thrusters-from's), and the report says how the faults
// the drives reported were taken.
std::string measuredThrustNotes(const BagData& d, const Topics& topics, const berth::ThrusterLayout& layout) {
  std::string s = "measured thrust from " + std::to_string(d.rec.commands.size()) + " samples of " + topics.thrust +
                  " (actual); the time constant written is thrusters.t0.time_constant of the thruster layout\n";
  for (std::size_t j = 0; j < d.faulted.size(); ++j) {
    if (d.faulted[j] == 0) continue;
    s += "note: thruster t" + std::to_string(j) + " reported a fault in " + std::to_string(d.faulted[j]) +
         " samples: its delivered thrust (actual) is used there as measured\n";
  }
  for (const auto& t : layout.thrusters) {
    if (t.time_constant != layout.thrusters[0].time_constant) {
      s += "note: the layout's thrusters have different time constants; the files give all four t0's\n";
      break;
    }
  }
  return s;
}

void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error(p.string() + ": cannot write");
}

std::string predictionCsv(const bi::Recording& rec, const berth::ThrusterLayout& layout, const bi::IdentifyResult& r,
                          double horizon) {
  std::string out = "t,u,v,r,u_pred,v_pred,r_pred,held_out\n";
  const auto& o = rec.odom;
  const double t_split = o.back().t - r.holdout_s;
  char line[256];
  for (std::size_t a = 0; a < o.size();) {
    std::size_t b = a;
    while (b + 1 < o.size() && o[b + 1].t - o[a].t <= horizon) ++b;
    const auto pred = bi::predictFreeRun(rec, layout, r.vessel, r.time_constant, a, b);
    for (std::size_t i = 0; i < pred.size(); ++i) {
      const auto& m = o[a + i];
      std::snprintf(line, sizeof line, "%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d\n", m.t, m.u, m.v, m.r, pred[i].u,
                    pred[i].v, pred[i].r, m.t >= t_split - 1e-9 ? 1 : 0);
      out += line;
    }
    a = b + 1;
  }
  return out;
}

// Reads the bag, fits, writes the files and prints the report; throws InsufficientData or
// std::invalid_argument (exit 2) before anything is written.
void identifyAndWrite(const std::string& bag, const std::string& out, const Topics& topics,
                      const berth::ThrusterLayout& thrusters, const bi::IdentifyOptions& opt,
                      const berth::VesselParams* start, const std::optional<berth::VesselModelConfig>& truth) {
  const BagData data = readBag(bag, topics);
  const bi::Recording& rec = data.rec;
  std::cerr << kNode << ": " << rec.odom.size() << " odometry samples, " << rec.commands.size()
            << (rec.measured_thrust ? " measured thrust samples (" + topics.thrust + ")" : std::string(" commands"))
            << " from " << bag << "\n";
  auto r = bi::identifyVessel(rec, thrusters, opt, start);
  if (rec.measured_thrust) r.time_constant = r.value[9] = thrusters.thrusters[0].time_constant;
  std::filesystem::create_directories(out);
  const std::filesystem::path dir(out);
  writeFile(dir / "identified_sim.yaml", bi::parameterFileYaml(r, "berth_sim", "", bag));
  writeFile(dir / "identified_mppi.yaml", bi::parameterFileYaml(r, "berth_mppi", "model.", bag));
  writeFile(dir / "identification.json", bi::reportJson(r));
  writeFile(dir / "prediction.csv", predictionCsv(rec, thrusters, r, opt.free_run_s));
  const std::string report =
      (truth ? bi::reportText(r, &truth->vessel, truth->thrusters.thrusters[0].time_constant) : bi::reportText(r)) +
      (rec.measured_thrust ? measuredThrustNotes(data, topics, thrusters) : "");
  writeFile(dir / "report.txt", report);
  std::cout << report << "wrote " << (dir / "identified_sim.yaml").string() << ", "
            << (dir / "identified_mppi.yaml").string() << "\n";
}

int run(berth::ComponentContext& ctx) {
  auto& cl = ctx.commandLine();
  auto& p = ctx.params();
  berth::ThrusterLayout thrusters = berth::thrusterLayoutFromParameters(p, "");
  berth::VesselParams start;  // the fit's start with identify.start_from_parameters
  start.m11 = p.declareDouble("identify.start.m11", start.m11, 1e-3, 1e6, "start value of m11 (kg)");
  start.m22 = p.declareDouble("identify.start.m22", start.m22, 1e-3, 1e6, "start value of m22 (kg)");
  start.m33 = p.declareDouble("identify.start.m33", start.m33, 1e-3, 1e6, "start value of m33 (kg m^2)");
  start.d11 = p.declareDouble("identify.start.d11", start.d11, 0.0, 1e6, "start value of d11 (N s/m)");
  start.d22 = p.declareDouble("identify.start.d22", start.d22, 0.0, 1e6, "start value of d22 (N s/m)");
  start.d33 = p.declareDouble("identify.start.d33", start.d33, 0.0, 1e6, "start value of d33 (N m s)");
  bi::IdentifyOptions opt;
  opt.window_s = p.declareDouble("identify.window_s", opt.window_s, 0.2, 60.0, "multiple-shooting window (s)");
  opt.holdout_fraction = p.declareDouble("identify.holdout_fraction", opt.holdout_fraction, 0.05, 0.5,
                                         "the recording's last part kept for validation");
  opt.min_duration_s =
      p.declareDouble("identify.min_duration_s", opt.min_duration_s, 1.0, 1e5, "shorter recordings are refused (s)");
  opt.min_force_fraction = p.declareDouble("identify.min_force_fraction", opt.min_force_fraction, 0.0, 1.0,
                                           "an axis whose force varies less than this x its range is not excited");
  opt.min_speed = p.declareDouble("identify.min_speed", opt.min_speed, 0.0, 10.0,
                                  "an axis moving less than this RMS (m/s, rad/s) is not excited");
  opt.fit_time_constant =
      p.declareBool("identify.fit_time_constant", opt.fit_time_constant, "fit the thrusters' time constant");
  opt.fit_quadratic_damping = p.declareBool("identify.fit_quadratic_damping", opt.fit_quadratic_damping,
                                            "fit quadratic damping (false: held at 0)");
  opt.initial_time_constant = p.declareDouble("identify.initial_time_constant", opt.initial_time_constant, 0.001,
                                              2.0, "start value of the time constant (s)");
  const bool start_from_params = p.declareBool(
      "identify.start_from_parameters", false,
      "start the fit from identify.start.* (default: an equation-error guess from the data)");
  ctx.finishParameters();

  const auto bag = cl.value("--bag");
  const auto out = cl.value("--out");
  if (!bag) throw berth::cli::UsageError("--bag DIR is required");
  if (!out) throw berth::cli::UsageError("--out DIR is required");
  Topics topics;
  topics.odom = cl.value("--odom-topic").value_or(topics.odom);
  topics.cmd = cl.value("--cmd-topic").value_or(topics.cmd);
  topics.thrust = cl.value("--thrust-topic").value_or("");
  if (cl.value("--thrust-topic") && topics.thrust.empty()) {
    throw berth::cli::UsageError("--thrust-topic: expected a topic name");
  }
  if (auto f = cl.value("--thrusters-from")) thrusters = bi::thrustersFromSimFile(*f);
  std::optional<berth::VesselModelConfig> truth;
  if (auto f = cl.value("--truth")) {
    berth::params::Parameters tp("berth_sim");
    tp.loadFile(*f);
    berth::VesselModelConfig sim_defaults;
    sim_defaults.thrusters = berth::ThrusterLayout::vesselDefault();
    truth = berth::vesselModelConfigFromParameters(tp, "", sim_defaults);
  }

  try {
    identifyAndWrite(*bag, *out, topics, thrusters, opt, start_from_params ? &start : nullptr, truth);
    return 0;
  } catch (const bi::InsufficientData& e) {
    std::cerr << kNode << ": cannot identify the model: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << kNode << ": bad recording: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode,
       "Fits the 3-DOF vessel model (masses, damping, thruster time constant) to a recorded bag of /odom and "
       "/cmd_thrust (or, with --thrust-topic, the drives' measured thrust); writes parameter files for berth_sim "
       "and berth_mppi.",
       true},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--thrusters-from", "FILE",
                     "take thrusters.t<i>.* from this berth_sim parameter file (instead of this tool's own keys)");
        cl.addOption("--bag", "DIR", "rosbag2 bag (MCAP or sqlite3) with the odometry and the thrust commands");
        cl.addOption("--out", "DIR", "where the parameter files and the report go (created)");
        cl.addOption("--odom-topic", "NAME", "nav_msgs/msg/Odometry topic (default /odom)");
        cl.addOption("--cmd-topic", "NAME", "berth_msgs/msg/ThrustCommand topic (default /cmd_thrust)");
        cl.addOption("--thrust-topic", "NAME",
                     "berth_msgs/msg/ThrusterStatus topic (e.g. /thruster_status): fit to the thrust the drives "
                     "delivered (actual, faults included) instead of the commands through the lag; the time "
                     "constant is then not identified (the files keep thrusters.t0.time_constant)");
        cl.addOption("--truth", "FILE", "a berth_sim parameter file with the true vessel: the report compares");
      },
      run);
}
