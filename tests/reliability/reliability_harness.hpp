// Shared pieces of the reliability tests: the three components started in real-time mode on a
// leased domain, and an in-process observer/injector participant (clock, commands, episode,
// diagnostics) that the tests use to time faults and to inject bad samples.
#pragma once

#include "berth/common/dds.hpp"
#include "docking_harness.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace berth::testing {

using namespace std::chrono_literals;

/// Watches a running system from the test process.
class Observer {
 public:
  explicit Observer(int domain) : part_(domain, "berth_reliability_test") {
    namespace bd = berth::dds;
    clock_ = part_.subscribe<rosgraph_msgs::msg::Clock>(
        "/clock", bd::QosProfile::kClock,
        [this](const rosgraph_msgs::msg::Clock& c, const auto&) { sim_time_.store(bd::fromTimeMsg(c.clock())); });
    cmd_ = part_.subscribe<berth_msgs::msg::ThrustCommand>(
        "/cmd_thrust", bd::QosProfile::kDefault, [this](const berth_msgs::msg::ThrustCommand& c, const auto&) {
          std::lock_guard<std::mutex> l(m_);
          modes_.emplace_back(bd::fromTimeMsg(c.header().stamp()), c.mode());
        });
    det_ = part_.subscribe<berth_msgs::msg::DockDetection>(
        "/dock/detection", bd::QosProfile::kDefault, [this](const berth_msgs::msg::DockDetection& d, const auto&) {
          if (!d.detected()) return;
          const double measured_at = bd::fromTimeMsg(d.header().stamp()) - d.age();
          std::lock_guard<std::mutex> l(m_);
          last_measured_ = std::max(last_measured_, measured_at);
        });
    diag_ = part_.subscribe<diagnostic_msgs::msg::DiagnosticArray>(
        "/diagnostics", bd::QosProfile::kDefault, [this](const diagnostic_msgs::msg::DiagnosticArray& a, const auto&) {
          std::lock_guard<std::mutex> l(m_);
          for (const auto& s : a.status()) {
            std::map<std::string, std::string> v;
            for (const auto& kv : s.values()) v[kv.key()] = kv.value();
            status_[s.name()] = {s.level(), s.message(), v};
          }
        });
  }
  double simTime() const { return sim_time_.load(); }
  /// Sim time of the newest scan that measured the dock, from /dock/detection (stamp - age); -1
  /// before any. Unlike simTime() (the /clock this process has read, which lags under load) it is
  /// the perception's own time.
  double lastMeasuredDetection() {
    std::lock_guard<std::mutex> l(m_);
    return last_measured_;
  }
  /// Waits until sim time reaches t (wall timeout).
  bool waitSimTime(double t, std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (simTime() >= t) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }
  std::vector<std::pair<double, std::uint8_t>> modes() {
    std::lock_guard<std::mutex> l(m_);
    return modes_;
  }
  struct Status {
    int level = -1;
    std::string message;
    std::map<std::string, std::string> values;
  };
  Status status(const std::string& name) {
    std::lock_guard<std::mutex> l(m_);
    auto it = status_.find(name);
    return it == status_.end() ? Status{} : it->second;
  }
  bool waitStatus(const std::string& name, int level, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (status(name).level == level) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  berth::dds::Participant& participant() { return part_; }

 private:
  berth::dds::Participant part_;
  std::atomic<double> sim_time_{-1.0};
  std::mutex m_;
  std::vector<std::pair<double, std::uint8_t>> modes_;
  std::map<std::string, Status> status_;
  double last_measured_ = -1.0;
  std::unique_ptr<berth::dds::Subscription<berth_msgs::msg::DockDetection>> det_;
  std::unique_ptr<berth::dds::Subscription<rosgraph_msgs::msg::Clock>> clock_;
  std::unique_ptr<berth::dds::Subscription<berth_msgs::msg::ThrustCommand>> cmd_;
  std::unique_ptr<berth::dds::Subscription<diagnostic_msgs::msg::DiagnosticArray>> diag_;
};

/// Real-time system: indexes of the three processes in a ProcessGroup.
struct RtSystem {
  int perception = -1, mppi = -1, sim = -1;
};

inline std::vector<std::string> perceptionArgs(int domain, const std::string& out) {
  return {"berth_perception", "--domain", std::to_string(domain), "--out", out};
}
inline std::vector<std::string> mppiArgs(int domain, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"berth_mppi", "--domain", std::to_string(domain), "--param", "sync.lockstep=false"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
inline std::vector<std::string> rtSimArgs(int domain, const std::string& out, const std::string& rate,
                                          std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"berth_sim", "--domain", std::to_string(domain), "--out", out, "--realtime",
                                "--rate-factor", rate, "--param", "linger_s=0"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

/// True when every number in the CSV is finite (no "nan"/"inf" text either).
inline bool allFinite(const std::string& csv) {
  if (csv.find("nan") != std::string::npos || csv.find("inf") != std::string::npos) return false;
  for (const auto& r : csvRows(csv)) {
    for (double v : r) {
      if (!std::isfinite(v)) return false;
    }
  }
  return true;
}

/// The number after `key` in a flat JSON text ("key": 12), NaN if absent.
inline double jsonNumber(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\":\\s*(-?[0-9.eE+-]+)");
  std::smatch m;
  return std::regex_search(json, m, re) ? std::strtod(std::string(m[1]).c_str(), nullptr) : std::nan("");
}

inline std::string tail(const std::string& s, std::size_t n = 3000) {
  return s.substr(s.size() > n ? s.size() - n : 0);
}

/// A real-time run of the three components on a leased domain, watched by an Observer.
struct RtRun {
  explicit RtRun(const std::string& name) : procs(testOutputDir(name)), out(procs.logDir() + "/run"), obs(domain.id()) {}

  /// Starts the perception and the controller (with `mppi_extra`), then, once both are ready,
  /// the simulator at `rate` sim seconds per wall second with `sim_extra`, writing to
  /// `sim_out` (default `out`).
  ::testing::AssertionResult start(const std::string& rate, const std::vector<std::string>& sim_extra,
                                   const std::vector<std::string>& mppi_extra = {}, const std::string& sim_out = "") {
    s.perception = procs.start("perception", perceptionArgs(domain.id(), out));
    s.mppi = procs.start("mppi", mppiArgs(domain.id(), mppi_extra));
    for (int i : {s.mppi, s.perception}) {
      if (!procs.waitForLog(i, "ready", 20s)) return ::testing::AssertionFailure() << "component not ready\n" << logs();
    }
    s.sim = procs.start("sim", rtSimArgs(domain.id(), sim_out.empty() ? out : sim_out, rate, sim_extra));
    return ::testing::AssertionSuccess();
  }
  /// The ends of the three logs, for failure messages (a process not started yet has none).
  std::string logs() const {
    const auto log = [this](int i, std::size_t n) { return i < 0 ? std::string("(not started)") : tail(procs.log(i), n); };
    return "--- sim ---\n" + log(s.sim, 3000) + "\n--- mppi ---\n" + log(s.mppi, 3000) + "\n--- perception ---\n" +
           log(s.perception, 1500);
  }

  DomainLease domain;
  ProcessGroup procs;
  std::string out;
  Observer obs;
  RtSystem s;
};

}  // namespace berth::testing
