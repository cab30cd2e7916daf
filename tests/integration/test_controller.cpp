// berth_test_controller: a minimal foreign controller for multi-process tests. It answers every
// control step seen on /odom with a constant ThrustCommand (step = round(t / period)), like
// any third-party controller plugging into berth_sim.
#include "berth/core/cli.hpp"
#include "berth/common/dds.hpp"

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

namespace bdds = berth::dds;

int main(int argc, char** argv) {
  berth::cli::CommandLine cl("berth_test_controller", "Answers each control step with a constant thrust.");
  cl.addOption("--domain", "N", "DDS domain id");
  cl.addOption("--thrust", "F0,F1,F2,F3", "constant thrusts (N)");
  cl.addOption("--period", "S", "control period (default 0.1 s)");
  cl.addSwitch("--mute", "match the topics but never answer (every step becomes a missed deadline)");
  cl.addOption("--wait-readers", "N",
               "answer nothing until the /cmd_thrust writer has matched N readers (e.g. the simulator and a "
               "recorder: a volatile reader matched late misses what was written before); at most 20 s");
  cl.addSwitch("--help", "print this help");
  try {
    cl.parse(argc, argv);
    if (cl.has("--help")) {
      std::cout << cl.usage();
      return 0;
    }
    const int domain = berth::cli::resolveDomainId(cl);
    const auto f = cl.numbers("--thrust", 4).value_or(std::vector<double>{0, 0, 0, 0});
    const double period = cl.number("--period").value_or(0.1);
    const bool mute = cl.has("--mute");
    const long wait_readers = cl.integer("--wait-readers", 0, 100).value_or(0);
    bdds::ShutdownSignal::install();
    bdds::Participant part(domain, "berth_test_controller");
    auto pub = part.publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bdds::QosProfile::kDefault);
    for (int i = 0; pub->matched() < wait_readers; ++i) {
      if (i == 200) throw std::runtime_error("--wait-readers " + std::to_string(wait_readers) + ": only " +
                                             std::to_string(pub->matched()) + " reader(s) matched in 20 s");
      if (bdds::ShutdownSignal::waitFor(std::chrono::milliseconds(100))) return 0;
    }
    std::int64_t last = -1;
    auto sub = part.subscribe<nav_msgs::msg::Odometry>(
        "/odom", bdds::QosProfile::kDefault, [&](const nav_msgs::msg::Odometry& o, const auto&) {
          const double t = bdds::fromTimeMsg(o.header().stamp());
          const auto step = static_cast<std::int64_t>(std::llround(t / period));
          if (mute || std::abs(t - step * period) > 1e-6 || step <= last) return;
          last = step;
          berth_msgs::msg::ThrustCommand c;
          c.header().stamp(o.header().stamp());
          c.header().frame_id("base_link");
          c.step(static_cast<std::uint64_t>(step));
          c.thrust({f[0], f[1], f[2], f[3]});
          pub->publish(c);
        });
    bdds::logLine(part.nodeName(), "INFO", "ready");
    while (!bdds::ShutdownSignal::waitFor(std::chrono::milliseconds(100))) {
    }
    return 0;
  } catch (const berth::cli::UsageError& e) {
    std::cerr << "berth_test_controller: " << e.what() << "\n\n" << cl.usage();
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "berth_test_controller: error: " << e.what() << "\n";
    return 1;
  }
}
