// Private to berth_identify_lib: the model as the identification integrates it (the thrusters'
// first-order lag on zero-order-held commands, the allocation as plain doubles, one RK4 step of
// the velocity dynamics) and the stages of identifyVessel that live outside identify.cpp.
// Included only by the identification's units, which are all compiled for the architecture's
// baseline as identify.cpp is (components/identify/CMakeLists.txt): the templates here are
// instantiated in several of them and must be the same code in each.
#pragma once

#include "berth/identify/identify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace berth::identify::detail {

inline constexpr const char* kAxisName[3] = {"surge", "sway", "yaw"};
inline constexpr double kHistoryS = 5.0;  // the lag is started this long before a window (exp(-5 s / T))
inline constexpr double kMaxTimeConstant = 2.0;

template <class T>
struct ModelParams {
  T m11, m22, m33, d11, d22, d33, d11q, d22q, d33q;
};

// Commands saturated to the thrusters' limits, with a zero command before the first one.
std::vector<CommandSample> saturatedCommands(const std::vector<CommandSample>& in, const ThrusterLayout& layout,
                                             double before);

// The model's input samples of a recording: its commands saturated (as above), or with measured
// thrust (Recording::measured_thrust) the samples as they are (LagTrack holds the first before it).
std::vector<CommandSample> inputThrusts(const Recording& rec, const ThrusterLayout& layout, double before);

// With measured thrust, the drives' commands aligned with the samples (Recording::drive_commands)
// when the recording has them, else nullptr.
inline const std::vector<Thrusts>* driveCommands(const Recording& rec) {
  return rec.measured_thrust && rec.drive_commands.size() == rec.commands.size() ? &rec.drive_commands : nullptr;
}

// The thrust of a first-order lag (time constant tau) following zero-order-held commands,
// evaluated at non-decreasing times: exact between command changes. With `measured` the samples
// are the delivered thrust itself, held before the first and after the last; tau is not used.
// Between two samples a, b: with the drive's command c towards b (`towards`, aligned with the
// samples) the first-order approach c + (a - c) q^w, q = (b - c) / (a - c), w the fraction of the
// interval (exact for a lagged drive whatever its time constant), where 0 < q < 1; otherwise (no
// commands, a drive that does not move towards its command: a fault, noise) linear.
template <class T>
class LagTrack {
 public:
  LagTrack(const std::vector<CommandSample>& cmds, double start, const T& tau, bool measured = false,
           const std::vector<Thrusts>* towards = nullptr)
      : c_(cmds), tau_(tau), now_(start), measured_(measured), towards_(towards) {
    k_ = static_cast<std::size_t>(
        std::upper_bound(c_.begin(), c_.end(), start, [](double t, const CommandSample& c) { return t < c.t; }) -
        c_.begin());
    k_ = k_ == 0 ? 0 : k_ - 1;
    for (int j = 0; j < kThrusterCount; ++j) f_[j] = T(c_[k_].thrust[static_cast<std::size_t>(j)]);
  }

  /// The thrusts at time t >= the previous call's.
  const std::array<T, kThrusterCount>& at(double t) {
    using std::exp;
    if (measured_) return interpolate(t);
    while (k_ + 1 < c_.size() && c_[k_ + 1].t <= t) {
      relax(c_[k_ + 1].t);
      ++k_;
    }
    relax(t);
    return f_;
  }

 private:
  const std::array<T, kThrusterCount>& interpolate(double t) {
    while (k_ + 1 < c_.size() && c_[k_ + 1].t <= t) ++k_;
    const auto& a = c_[k_].thrust;
    // c_[k_].t <= t < c_[k_ + 1].t here (or the last sample): the span is positive.
    const bool between = k_ + 1 < c_.size() && t > c_[k_].t;
    const double w = between ? (t - c_[k_].t) / (c_[k_ + 1].t - c_[k_].t) : 0.0;
    for (int j = 0; j < kThrusterCount; ++j) {
      const auto i = static_cast<std::size_t>(j);
      f_[j] = T(between ? between2(a[i], c_[k_ + 1].thrust[i], i, w) : a[i]);
    }
    now_ = t;
    return f_;
  }

  // From a (sample k_) to b (sample k_ + 1) at the fraction w of the interval.
  double between2(double a, double b, std::size_t i, double w) const {
    if (towards_) {
      const double c = (*towards_)[k_ + 1][i];
      const double q = a != c ? (b - c) / (a - c) : 0.0;
      if (q > 1e-9 && q < 1.0 - 1e-9) return c + (a - c) * std::pow(q, w);
    }
    return a + w * (b - a);
  }

  void relax(double t) {
    using std::exp;
    if (t <= now_) return;
    const T a = exp(-(t - now_) / tau_);
    for (int j = 0; j < kThrusterCount; ++j) {
      const double c = c_[k_].thrust[static_cast<std::size_t>(j)];
      f_[j] = c + (f_[j] - c) * a;
    }
    now_ = t;
  }

  const std::vector<CommandSample>& c_;
  T tau_;
  double now_;
  bool measured_;
  const std::vector<Thrusts>* towards_;
  std::size_t k_ = 0;
  std::array<T, kThrusterCount> f_;
};

// tau = B f as plain doubles (berth/core/thrusters.hpp: X = f cos a, Y = f sin a,
// N = x f sin a - y f cos a).
struct Allocation {
  double b[3][kThrusterCount];
  explicit Allocation(const ThrusterLayout& l) {
    for (int j = 0; j < kThrusterCount; ++j) {
      const auto& t = l.thrusters[static_cast<std::size_t>(j)];
      b[0][j] = std::cos(t.angle);
      b[1][j] = std::sin(t.angle);
      b[2][j] = t.x * std::sin(t.angle) - t.y * std::cos(t.angle);
    }
  }
  double operator()(int row, int col) const { return b[row][col]; }
};

template <class T>
BodyForceT<T> bodyForce(const Allocation& B, const std::array<T, kThrusterCount>& f) {
  BodyForceT<T> tau{T(0.0), T(0.0), T(0.0)};
  for (int j = 0; j < kThrusterCount; ++j) {
    tau.X += B(0, j) * f[j];
    tau.Y += B(1, j) * f[j];
    tau.N += B(2, j) * f[j];
  }
  return tau;
}

// One step of the velocity dynamics (the one vessel model, berth/core/vessel_model.hpp) from t
// to t + h, the thrust from the lag track; RK4 with the force at t, t + h/2 and t + h.
template <class T>
void stepVelocity(const ModelParams<T>& p, T nu[3], LagTrack<T>& lag, const Allocation& B,
                  double t, double h) {
  VesselStateT<T> s{T(0.0), T(0.0), T(0.0), nu[0], nu[1], nu[2]};
  const BodyForceT<T> f0 = bodyForce(B, lag.at(t));
  const BodyForceT<T> f1 = bodyForce(B, lag.at(t + 0.5 * h));
  const BodyForceT<T> f2 = bodyForce(B, lag.at(t + h));
  auto deriv = [&](const VesselStateT<T>& x, const BodyForceT<T>& f) { return vesselDerivative(p, x, f); };
  auto add = [](VesselStateT<T> x, const VesselStateT<T>& d, double k) {
    x.u = x.u + k * d.u;
    x.v = x.v + k * d.v;
    x.r = x.r + k * d.r;
    return x;
  };
  const auto k1 = deriv(s, f0);
  const auto k2 = deriv(add(s, k1, 0.5 * h), f1);
  const auto k3 = deriv(add(s, k2, 0.5 * h), f1);
  const auto k4 = deriv(add(s, k3, h), f2);
  nu[0] = nu[0] + (h / 6.0) * (k1.u + 2.0 * k2.u + 2.0 * k3.u + k4.u);
  nu[1] = nu[1] + (h / 6.0) * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v);
  nu[2] = nu[2] + (h / 6.0) * (k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r);
}

template <class T>
ModelParams<T> modelFrom(const T* th) {
  return {th[0], th[1], th[2], th[3], th[4], th[5], th[6], th[7], th[8]};
}

VesselParams vesselFrom(const double* th);

inline double rms(double sum_sq, std::size_t n) { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }

std::string fmtd(double v, int digits = 3);

// --- Before the fit (identify_guess.cpp) ---

// The recording's sizes, orders and duration; throws InsufficientData / std::invalid_argument.
void checkInput(const Recording& rec, const IdentifyOptions& opt);

// The forces (X, Y, N) at the odometry times with a given lag, for the checks and the guess.
std::vector<BodyForce> forcesAt(const Recording& rec, const std::vector<CommandSample>& cmds,
                                const ThrusterLayout& layout, double tau);

// Each axis of the training part odom[0, end) must be driven (its force varies) and must move.
void checkExcitation(const Recording& rec, const std::vector<BodyForce>& f, std::size_t end,
                     const ThrusterLayout& layout, const IdentifyOptions& opt);

// The fit's start: the user's values, else the equation-error guess (kept positive).
std::array<double, kParameterCount> startParameters(const Recording& rec, const std::vector<BodyForce>& forces,
                                                    std::size_t split, double tau0, const IdentifyOptions& opt,
                                                    const VesselParams* initial);

// Residual weights: 1 / the velocity noise of each axis over odom[0, split).
std::array<double, 3> residualWeights(const std::vector<VelocitySample>& o, std::size_t split);

// --- After the fit (identify_holdout.cpp) ---

// Warnings on the fitted parameters of `res` (value, stddev, fitted set): appended to its warnings.
void warnAboutParameters(IdentifyResult& res);

// The held-out part odom[split, end): one-step and free-run prediction errors with the fitted
// model of `res`, the velocities' own scale, and a warning per axis predicted poorly.
void evaluateHeldOut(const Recording& rec, const std::vector<CommandSample>& cmds, const ThrusterLayout& thrusters,
                     std::size_t split, const IdentifyOptions& opt, IdentifyResult& res);

}  // namespace berth::identify::detail
