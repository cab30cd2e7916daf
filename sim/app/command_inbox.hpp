// CommandInbox: the latest ThrustCommand and DockDetection, handed from the DDS listener threads
// to the stepping loop. Checked on arrival (non-finite thrust and non-finite stamps rejected,
// thrust outside the limits reported as clamped, detections from the future ignored), waited
// for in lockstep, judged by age in real time.
#pragma once

#include "berth/common/dds.hpp"
#include "berth/core/log.hpp"
#include "berth/core/thrusters.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>

namespace berth::sim_app {

/// What the real-time loop finds in the inbox at one physics step.
struct RealtimeCommand {
  enum class Verdict {
    kNone,        ///< no command held
    kCurrent,     ///< `thrust` of command `step` applies
    kLate,        ///< a new command answers odometry older than the watchdog: dropped
    kFromFuture,  ///< a new command stamped past max_future_s: dropped, counted as rejected
    kStale,       ///< no command within the watchdog (wall x rate factor): dropped
  };
  Verdict verdict = Verdict::kNone;
  Thrusts thrust{};
  std::uint64_t step = 0;
  double stamp = 0.0;  ///< the command's stamp (s)
};

/// The perception's chosen berth and its reason, as the latest detection carried them
/// (DockDetection.berth_id, target_reason; berth survey mode), made printable and bounded.
struct TargetNote {
  std::string berth_id, reason;
};

class CommandInbox {
 public:
  /// `sim_time` is the loop's sim time as the listener threads see it.
  CommandInbox(const ThrusterLayout& limits, double max_future_s, const std::atomic<double>& sim_time);

  /// Listener thread: keeps a valid command as the latest one.
  void receiveCommand(const berth_msgs::msg::ThrustCommand& c);
  /// Listener thread: raises the stamp of the latest detection.
  void receiveDetection(const berth_msgs::msg::DockDetection& d);

  /// Lockstep: waits up to timeout_s (wall) for the command of `step`; false on a timeout or a
  /// shutdown request.
  bool waitCommand(std::uint64_t step, double timeout_s, Thrusts& out);
  /// Lockstep: waits up to timeout_s (wall) for a detection stamped `stamp` or later.
  bool waitDetection(double stamp, double timeout_s);

  /// Real time: the latest command judged at `sim_time`; a new one is judged late or from the
  /// future once, a held one stale when older than watchdog_s (wall s x rate_factor).
  RealtimeCommand takeRealtime(double sim_time, double watchdog_s, double rate_factor);

  /// A new episode: no command, no detection, no counts (as at construction).
  void reset();

  /// The target note of the latest detection (by stamp).
  TargetNote target() const;
  std::uint64_t rejected() const;
  std::uint64_t clamped() const;

 private:
  using Clock = std::chrono::steady_clock;
  bool outsideLimits(const berth_msgs::msg::ThrustCommand& c) const;
  /// Waits on the condition until `answered()` (true), the shutdown request or the timeout.
  template <class Pred>
  bool waitFor(std::unique_lock<std::mutex>& l, double timeout_s, Pred answered);

  const ThrusterLayout limits_;
  const double max_future_s_;
  const std::atomic<double>& sim_time_;
  RateLimitedWarning bad_cmd_warning_, clamp_warning_, bad_det_warning_;

  mutable std::mutex m_;
  std::condition_variable cv_;
  berth_msgs::msg::ThrustCommand cmd_;
  bool have_cmd_ = false;
  Clock::time_point cmd_wall_{};
  double cmd_stamp_ = 0.0;
  bool cmd_new_ = false;  ///< not yet judged late or from the future
  double last_detection_stamp_ = -1.0;
  TargetNote target_;
  std::uint64_t rejected_ = 0;
  std::uint64_t clamped_ = 0;
};

}  // namespace berth::sim_app
