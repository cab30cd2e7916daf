// CommandInbox (command_inbox.hpp): checks on arrival, lockstep waits, real-time judging.
#include "command_inbox.hpp"

#include <algorithm>
#include <cmath>

namespace berth::sim_app {

namespace bd = berth::dds;

namespace {

bool finiteThrust(const berth_msgs::msg::ThrustCommand& c) {
  for (double f : c.thrust()) {
    if (!std::isfinite(f)) return false;
  }
  return true;
}

Thrusts thrustOf(const berth_msgs::msg::ThrustCommand& c) {
  Thrusts out{};
  for (int i = 0; i < kThrusterCount; ++i) out[i] = c.thrust()[i];
  return out;
}

/// `s` with every byte outside printable ASCII as '?' (a sample's string goes into logs and
/// result.json), cut to `max` characters.
std::string printable(const std::string& s, std::size_t max) {
  std::string out = s.substr(0, max);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  }
  if (s.size() > max) out += "...";
  return out;
}

}  // namespace

CommandInbox::CommandInbox(const ThrusterLayout& limits, double max_future_s, const std::atomic<double>& sim_time)
    : limits_(limits), max_future_s_(max_future_s), sim_time_(sim_time) {}

bool CommandInbox::outsideLimits(const berth_msgs::msg::ThrustCommand& c) const {
  const auto& th = limits_.thrusters;
  bool out_of_range = false;
  for (int i = 0; i < kThrusterCount; ++i) {
    const double f = c.thrust()[static_cast<std::size_t>(i)];
    out_of_range = out_of_range || f < th[static_cast<std::size_t>(i)].f_min - 1e-9 ||
                   f > th[static_cast<std::size_t>(i)].f_max + 1e-9;
  }
  return out_of_range;
}

void CommandInbox::receiveCommand(const berth_msgs::msg::ThrustCommand& c) {
  if (!finiteThrust(c)) {
    bad_cmd_warning_.warn("rejected a ThrustCommand with non-finite thrust (step " + std::to_string(c.step()) +
                          "); expected 4 finite forces in N");
    std::lock_guard<std::mutex> l(m_);
    ++rejected_;
    return;
  }
  // Huge finite thrusts are clamped by the thrusters' saturation in the physics; say so.
  const bool out_of_range = outsideLimits(c);
  if (out_of_range) {
    clamp_warning_.warn("clamped a ThrustCommand with thrust outside the thrusters' limits (step " +
                        std::to_string(c.step()) + "); saturated to [f_min, f_max]");
  }
  const double stamp = bd::fromTimeMsg(c.header().stamp());
  std::lock_guard<std::mutex> l(m_);
  if (out_of_range) ++clamped_;
  if (!std::isfinite(stamp)) {
    ++rejected_;
    return;
  }
  cmd_ = c;
  cmd_stamp_ = stamp;
  cmd_new_ = true;
  have_cmd_ = true;
  cmd_wall_ = Clock::now();
  cv_.notify_all();
}

void CommandInbox::receiveDetection(const berth_msgs::msg::DockDetection& d) {
  const double stamp = bd::fromTimeMsg(d.header().stamp());
  // A detection stamped after any scan published so far must not release a later wait.
  if (!std::isfinite(stamp) || stamp > sim_time_.load() + max_future_s_) {
    bad_det_warning_.warn("ignored a DockDetection stamped t = " + formatFixed(stamp, 2) + " s, after sim time " +
                          formatFixed(sim_time_.load(), 2) + " s (realtime.max_future_s)");
    return;
  }
  std::lock_guard<std::mutex> l(m_);
  if (stamp >= last_detection_stamp_) target_ = {printable(d.berth_id(), 32), printable(d.target_reason(), 400)};
  last_detection_stamp_ = std::max(last_detection_stamp_, stamp);
  cv_.notify_all();
}

TargetNote CommandInbox::target() const {
  std::lock_guard<std::mutex> l(m_);
  return target_;
}

void CommandInbox::reset() {
  std::lock_guard<std::mutex> l(m_);
  cmd_ = {};
  have_cmd_ = false;
  cmd_wall_ = {};
  cmd_stamp_ = 0.0;
  cmd_new_ = false;
  last_detection_stamp_ = -1.0;
  target_ = {};
  rejected_ = 0;
  clamped_ = 0;
}

template <class Pred>
bool CommandInbox::waitFor(std::unique_lock<std::mutex>& l, double timeout_s, Pred answered) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  while (!answered()) {
    if (bd::ShutdownSignal::requested()) return false;
    if (cv_.wait_until(l, std::min(deadline, Clock::now() + std::chrono::milliseconds(50))) ==
            std::cv_status::timeout &&
        Clock::now() >= deadline) {
      return false;
    }
  }
  return true;
}

bool CommandInbox::waitCommand(std::uint64_t step, double timeout_s, Thrusts& out) {
  std::unique_lock<std::mutex> l(m_);
  if (!waitFor(l, timeout_s, [&] { return have_cmd_ && cmd_.step() == step; })) return false;
  out = thrustOf(cmd_);
  return true;
}

bool CommandInbox::waitDetection(double stamp, double timeout_s) {
  std::unique_lock<std::mutex> l(m_);
  return waitFor(l, timeout_s, [&] { return last_detection_stamp_ >= stamp - 1e-9; });
}

RealtimeCommand CommandInbox::takeRealtime(double sim_time, double watchdog_s, double rate_factor) {
  using Verdict = RealtimeCommand::Verdict;
  std::lock_guard<std::mutex> l(m_);
  RealtimeCommand out;
  out.stamp = cmd_stamp_;
  const double age_s = std::chrono::duration<double>(Clock::now() - cmd_wall_).count() * rate_factor;
  // A command answering odometry older than the watchdog (a late command), or stamped in the
  // future, is dropped like a stale one. Judged once per received command; a command that was
  // on time and then not followed by another one is the watchdog's case.
  const double lag_s = sim_time - cmd_stamp_;
  const bool judge_new = cmd_new_;
  cmd_new_ = false;
  if (!have_cmd_) return out;
  if (age_s > watchdog_s) {
    out.verdict = Verdict::kStale;
  } else if (judge_new && lag_s > watchdog_s) {
    out.verdict = Verdict::kLate;
  } else if (judge_new && -lag_s > max_future_s_) {
    out.verdict = Verdict::kFromFuture;
    ++rejected_;
  } else {
    out.verdict = Verdict::kCurrent;
    out.thrust = thrustOf(cmd_);
    out.step = cmd_.step();
    return out;
  }
  have_cmd_ = false;
  return out;
}

std::uint64_t CommandInbox::rejected() const {
  std::lock_guard<std::mutex> l(m_);
  return rejected_;
}

std::uint64_t CommandInbox::clamped() const {
  std::lock_guard<std::mutex> l(m_);
  return clamped_;
}

}  // namespace berth::sim_app
