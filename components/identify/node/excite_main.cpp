// berth_excite: the identification manoeuvre as a controller. Answers the first /odom sample of
// every control step (berth/core/control_grid.hpp: on the tick in lockstep with berth_sim, just
// after it from a real boat's odometry) with the seeded excitation of berth/identify/excitation.hpp on /cmd_thrust, for
// excite.duration_s of odometry time; then zero thrust until it is stopped; zero thrust while
// /estop is engaged. Thruster geometry and
// limits: thrusters.t<i>.* (the same keys as berth_sim). docs/identification.md.
#include "berth/common/conversions.hpp"
#include "berth/common/dds.hpp"
#include "berth/common/estop.hpp"
#include "berth/core/component.hpp"
#include "berth/core/control_grid.hpp"
#include "berth/core/parameters.hpp"
#include "berth/core/vessel_config.hpp"
#include "berth/identify/excitation.hpp"
#include "berth/identify/recording.hpp"

#include <atomic>
#include <cmath>
#include <stdexcept>

namespace bd = berth::dds;
namespace bi = berth::identify;

namespace {

constexpr const char* kNode = "berth_excite";

/// /cmd_thrust. Waiting for readers means a recorder is among them (the identification loop):
/// keep every command until each reader has it (KEEP_ALL; the writer blocks, up to 10 s, for a
/// reader that lags). With the default depth of 10 a recorder slowed by a loaded machine lost
/// commands the fit then missed (a CI run: 939 of 1210).
std::unique_ptr<bd::Publisher<berth_msgs::msg::ThrustCommand>> commandPublisher(bd::Participant& part,
                                                                                long wait_readers) {
  bd::EndpointOptions o;
  o.keep_all = wait_readers > 0;
  return part.publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bd::QosProfile::kDefault, o);
}

int run(berth::ComponentContext& ctx) {
  auto& p = ctx.params();
  auto& cl = ctx.commandLine();
  bi::ExcitationConfig ec;
  ec.seed = static_cast<std::uint64_t>(p.declareInt("excite.seed", 1, 0, 1'000'000'000, "seed of the excitation"));
  const double duration = p.declareDouble("excite.duration_s", 120.0, 1.0, 36000.0, "length of the manoeuvre (s)");
  ec.amplitude = p.declareDouble("excite.amplitude", ec.amplitude, 0.05, 1.0,
                                 "fraction of each axis' largest force the levels reach");
  ec.min_hold_s = p.declareDouble("excite.min_hold_s", ec.min_hold_s, 0.05, 60.0, "shortest hold of a level (s)");
  ec.max_hold_s = p.declareDouble("excite.max_hold_s", ec.max_hold_s, 0.05, 60.0, "longest hold of a level (s)");
  ec.radius = p.declareDouble("excite.radius", ec.radius, 0.5, 1000.0, "safe area around the start (m)");
  ec.max_speed = p.declareDouble("excite.max_speed", ec.max_speed, 0.05, 20.0, "speed limit (m/s)");
  ec.max_yaw_rate = p.declareDouble("excite.max_yaw_rate", ec.max_yaw_rate, 0.05, 10.0, "yaw-rate limit (rad/s)");
  ec.axes = {p.declareBool("excite.surge", true, "excite surge"), p.declareBool("excite.sway", true, "excite sway"),
             p.declareBool("excite.yaw", true, "excite yaw")};
  const double period = p.declareDouble("control.period", 0.1, 0.01, 1.0, "control step (s), as berth_sim's");
  berth::ThrusterLayout layout = berth::thrusterLayoutFromParameters(p, "");
  ctx.finishParameters();
  if (auto f = cl.value("--thrusters-from")) layout = bi::thrustersFromSimFile(*f);
  if (ec.min_hold_s > ec.max_hold_s) {
    throw berth::params::ParameterError("excite.min_hold_s (" + std::to_string(ec.min_hold_s) +
                                        ") must not exceed excite.max_hold_s (" + std::to_string(ec.max_hold_s) + ")");
  }
  const long wait_readers = cl.integer("--wait-readers", 0, 100).value_or(0);

  bd::ShutdownSignal::install();
  bi::Excitation excitation(ec, layout);
  bd::Participant part(ctx.domainId(), kNode);
  auto pub = commandPublisher(part, wait_readers);
  for (int i = 0; pub->matched() < wait_readers; ++i) {
    if (i == 200) {
      throw std::runtime_error("--wait-readers " + std::to_string(wait_readers) + ": only " +
                               std::to_string(pub->matched()) + " reader(s) matched in 20 s");
    }
    if (bd::ShutdownSignal::waitFor(std::chrono::milliseconds(100))) return 0;
  }
  // /estop stops the manoeuvre at once (zero thrust while engaged; docs/controller.md).
  bd::EstopSubscription estop(part, [](bool engaged) {
    bd::logLine(kNode, engaged ? "WARN" : "INFO", engaged ? "estop engaged: zero thrust" : "estop released");
  });
  std::int64_t last = -1;
  double t_start = -1.0;
  std::atomic<bool> done{false};
  auto sub = part.subscribe<nav_msgs::msg::Odometry>(
      "/odom", bd::QosProfile::kDefault, [&](const nav_msgs::msg::Odometry& o, const auto&) {
        const double t = bd::fromTimeMsg(o.header().stamp());
        if (!std::isfinite(t)) return;
        const std::int64_t step = berth::controlStepOf(t, period);
        if (step <= last) return;
        last = step;
        if (t_start < 0.0) t_start = t;
        berth::VesselState s{o.pose().pose().position().x(), o.pose().pose().position().y(),
                             berth::dds::quaternionToYaw(o.pose().pose().orientation()),
                             o.twist().twist().linear().x(), o.twist().twist().linear().y(),
                             o.twist().twist().angular().z()};
        berth::Thrusts f{};
        if (estop.engaged()) {
          f = {};
        } else if (t - t_start < duration) {
          f = excitation.command(t, s);
        } else if (!done.exchange(true)) {
          bd::logLine(kNode, "INFO", "excitation done after " + std::to_string(duration) + " s: zero thrust");
        }
        berth_msgs::msg::ThrustCommand c;
        c.header().stamp(o.header().stamp());
        c.header().frame_id("base_link");
        c.step(static_cast<std::uint64_t>(step));
        c.thrust({f[0], f[1], f[2], f[3]});
        c.mode(done ? 3 : 0);
        pub->publish(c);
      });
  bd::logLine(kNode, "INFO", "ready: excitation seed " + std::to_string(ec.seed) + ", " + std::to_string(duration) +
                                 " s, safe radius " + std::to_string(ec.radius) + " m");
  while (!bd::ShutdownSignal::waitFor(std::chrono::milliseconds(100))) {
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode,
       "Drives the vessel through a seeded, bounded excitation (multi-level PRBS on surge, sway and yaw) for "
       "system identification (berth_identify).",
       true},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--thrusters-from", "FILE",
                     "take thrusters.t<i>.* from this berth_sim parameter file (instead of this tool's own keys)");
        cl.addOption("--wait-readers", "N",
                     "publish nothing until /cmd_thrust has N readers (the simulator and a recorder), at most 20 s");
      },
      run);
}
