#include "berth/sim/episode.hpp"

#include "berth/core/json_writer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace berth::sim {

const char* toString(EpisodeOutcome o) {
  switch (o) {
    case EpisodeOutcome::running: return "running";
    case EpisodeOutcome::docked: return "docked";
    case EpisodeOutcome::collision: return "collision";
    case EpisodeOutcome::timeout: return "timeout";
    case EpisodeOutcome::aborted: return "aborted";
  }
  return "?";
}

EpisodeMonitor::EpisodeMonitor(const EpisodeConfig& config, const DockSpec& dock, double physics_dt)
    : config_(config), dock_(dock), dt_(physics_dt) {
  reset(VesselState{});
}

void EpisodeMonitor::reset(const VesselState& start, double t0) {
  outcome_ = EpisodeOutcome::running;
  abort_reason_.clear();
  targets_.clear();
  t0_ = t_ = t0;
  hold_start_ = docked_time_ = -1.0;
  start_ = last_ = start;
  path_length_ = lateral_dev_ = 0.0;
  prev_au_ = prev_av_ = jerk_sum_ = 0.0;
  steps_ = jerk_samples_ = 0;
  min_clearance_ = std::numeric_limits<double>::infinity();
  time_warning_ = time_critical_ = effort_ = 0.0;
  have_command_ = false;
  smooth_sum_ = 0.0;
  smooth_samples_ = missed_deadlines_ = 0;
  estop_time_ = 0.0;
  speed_window_.assign(static_cast<std::size_t>(std::max(1.0, std::ceil(config_.hold_time / dt_))), 0.0);
  speed_next_ = speed_count_ = 0;
}

double EpisodeMonitor::positionError(const VesselState& s) const {
  return std::hypot(s.x - dock_.pose.x, s.y - dock_.pose.y);
}

double EpisodeMonitor::headingError(const VesselState& s) const { return std::abs(wrapAngle(s.psi - dock_.pose.psi)); }

bool EpisodeMonitor::withinTolerances(const VesselState& s, const DockingTolerances& tol) const {
  return positionError(s) <= tol.position && headingError(s) <= degToRad(tol.heading_deg) &&
         std::hypot(s.u, s.v) <= tol.speed && std::abs(s.r) <= tol.yaw_rate;
}

void EpisodeMonitor::judgeAnyOf(std::vector<DockSpec> docks, std::vector<std::string> ids) {
  candidates_ = std::move(docks);
  candidate_ids_ = std::move(ids);
  candidate_ids_.resize(candidates_.size());
  judged_ = 0;
  if (!candidates_.empty()) dock_ = candidates_.front();
}

void EpisodeMonitor::update(double t, const VesselState& s, const Thrusts& actual, double clearance, bool contact) {
  if (finished()) return;
  if (!candidates_.empty()) {  // the nearest candidate is the one judged (and its hold goes on)
    std::size_t best = judged_;
    for (std::size_t i = 0; i < candidates_.size(); ++i) {
      const auto d = [&](std::size_t k) { return std::hypot(s.x - candidates_[k].pose.x, s.y - candidates_[k].pose.y); };
      if (d(i) < d(best)) best = i;
    }
    if (best != judged_) hold_start_ = -1.0;
    judged_ = best;
    dock_ = candidates_[best];
  }
  const double dt = t - t_;
  t_ = t;

  path_length_ += std::hypot(s.x - last_.x, s.y - last_.y);
  if (dt > 0.0) {
    const double au = (s.u - last_.u) / dt, av = (s.v - last_.v) / dt;
    if (steps_ > 0) {
      jerk_sum_ += std::hypot(au - prev_au_, av - prev_av_) / dt;
      ++jerk_samples_;
    }
    prev_au_ = au;
    prev_av_ = av;
  }
  ++steps_;
  last_ = s;

  // Lateral deviation inside the berth: axial coordinate between entry point and back wall.
  const Vec2 rel = Vec2{s.x, s.y} - dock_.pose.position();
  const Vec2 dir = dock_.direction();
  const double axial = rel.dot(dir);
  if (axial >= -dock_.entry_distance && axial <= dock_.back_offset) {
    lateral_dev_ = std::max(lateral_dev_, std::abs(dir.x() * rel.y() - dir.y() * rel.x()));
  }

  min_clearance_ = std::min(min_clearance_, clearance);
  switch (config_.zones.classify(clearance)) {
    case ClearanceZone::critical: time_critical_ += dt; break;
    case ClearanceZone::warning: time_warning_ += dt; break;
    case ClearanceZone::safe: break;
  }
  for (const double f : actual) effort_ += f * f * dt;

  speed_window_[speed_next_] = std::hypot(s.u, s.v);
  speed_next_ = (speed_next_ + 1) % speed_window_.size();
  speed_count_ = std::min(speed_count_ + 1, speed_window_.size());

  if (contact) {
    outcome_ = EpisodeOutcome::collision;
    return;
  }
  if (withinTolerances(s, config_.docked)) {
    if (hold_start_ < 0.0) hold_start_ = t;
    // The small slack absorbs accumulated rounding of t over a hold of many steps.
    if (t - hold_start_ >= config_.hold_time - 1e-9) {
      outcome_ = EpisodeOutcome::docked;
      docked_time_ = hold_start_;
      return;
    }
  } else {
    hold_start_ = -1.0;
  }
  if (t - t0_ >= config_.max_time - 1e-9) outcome_ = EpisodeOutcome::timeout;
}

void EpisodeMonitor::recordControlStep(const Thrusts& command) {
  if (have_command_ && !finished()) {
    for (int i = 0; i < kThrusterCount; ++i) smooth_sum_ += std::abs(command[i] - last_command_[i]);
    smooth_samples_ += kThrusterCount;
  }
  last_command_ = command;
  have_command_ = true;
}

void EpisodeMonitor::abort(const std::string& reason) {
  if (finished()) return;
  outcome_ = EpisodeOutcome::aborted;
  abort_reason_ = reason;
}

EpisodeMetrics EpisodeMonitor::metrics() const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  EpisodeMetrics m;
  m.outcome = outcome_;
  m.abort_reason = abort_reason_;
  if (!candidates_.empty()) m.berth = candidate_ids_[judged_];
  m.sim_time = t_ - t0_;
  m.position_error = positionError(last_);
  m.angle_error_deg = radToDeg(headingError(last_));
  m.final_speed = std::hypot(last_.u, last_.v);
  m.final_yaw_rate = std::abs(last_.r);
  m.total_time = docked_time_ >= 0.0 ? docked_time_ - t0_ : m.sim_time;
  m.path_length = path_length_;
  m.path_efficiency = path_length_ > 1e-9 ? std::hypot(last_.x - start_.x, last_.y - start_.y) / path_length_ : kNaN;
  m.mean_jerk = jerk_samples_ > 0 ? jerk_sum_ / static_cast<double>(jerk_samples_) : 0.0;
  m.lateral_deviation = lateral_dev_;
  if (speed_count_ > 0) {
    double sum = 0.0, sum2 = 0.0;
    for (std::size_t i = 0; i < speed_count_; ++i) sum += speed_window_[i];
    const double mean = sum / static_cast<double>(speed_count_);
    for (std::size_t i = 0; i < speed_count_; ++i) sum2 += (speed_window_[i] - mean) * (speed_window_[i] - mean);
    m.velocity_stability = std::sqrt(sum2 / static_cast<double>(speed_count_));
  }
  m.min_clearance = min_clearance_;
  m.time_in_warning = time_warning_;
  m.time_in_critical = time_critical_;
  m.control_effort = effort_;
  m.thrust_smoothness = smooth_samples_ > 0 ? smooth_sum_ / static_cast<double>(smooth_samples_) : 0.0;
  m.seed_success = withinTolerances(last_, config_.seed_success);
  m.missed_deadlines = missed_deadlines_;
  m.estop_time = estop_time_;
  m.targets = targets_;
  return m;
}

void EpisodeMonitor::noteTarget(double t, const std::string& berth, const std::string& reason) {
  if (!targets_.empty() && targets_.back().berth == berth && targets_.back().reason == reason) return;
  if (targets_.empty() && berth.empty() && reason.empty()) return;
  targets_.push_back({t, berth, reason});
}

std::string EpisodeMetrics::toJson() const {
  JsonObjectWriter w;
  w.string("outcome", toString(outcome));
  if (!abort_reason.empty()) w.string("abort_reason", abort_reason);
  if (!berth.empty()) w.string("berth", berth);
  if (!targets.empty()) {
    std::string a = "[";
    for (std::size_t i = 0; i < targets.size(); ++i) {
      JsonObjectWriter o;
      o.number("t", targets[i].t, 2).string("berth", targets[i].berth).string("reason", targets[i].reason);
      a += (i ? "," : "") + o.str();
    }
    w.raw("targets", a + "]");
  }
  w.number("sim_time", sim_time, 3)
      .number("position_error", position_error)
      .number("angle_error_deg", angle_error_deg)
      .number("final_speed", final_speed)
      .number("final_yaw_rate", final_yaw_rate)
      .number("total_time", total_time, 3)
      .number("path_length", path_length)
      .number("path_efficiency", path_efficiency)
      .number("mean_jerk", mean_jerk)
      .number("lateral_deviation", lateral_deviation)
      .number("velocity_stability", velocity_stability)
      .number("min_clearance", min_clearance)
      .number("time_in_warning", time_in_warning, 3)
      .number("time_in_critical", time_in_critical, 3)
      .number("control_effort", control_effort)
      .number("thrust_smoothness", thrust_smoothness)
      .boolean("seed_success", seed_success)
      .number("estop_time", estop_time, 3)
      .integer("missed_deadlines", missed_deadlines);
  return w.str();
}

}  // namespace berth::sim
