// The identification (identify.hpp): equation-error guess, then Ceres multiple shooting.
// The only unit of berth_identify_lib that includes Ceres. It is compiled for the architecture's
// baseline, as Debian's Ceres is (components/identify/CMakeLists.txt), while berth_core may be
// built with -march=native: so no Eigen type whose alignment depends on the flags crosses into
// or out of this file (the allocation matrix is rebuilt here as plain doubles; the small least
// squares of the first guess is solved by hand).
#include "berth/identify/identify.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>

namespace berth::identify {
namespace {

constexpr const char* kAxisName[3] = {"surge", "sway", "yaw"};
constexpr double kHistoryS = 5.0;  // the lag is started this long before a window (exp(-5 s / T))
constexpr double kMaxTimeConstant = 2.0;

template <class T>
struct ModelParams {
  T m11, m22, m33, d11, d22, d33, d11q, d22q, d33q;
};

// Commands saturated to the thrusters' limits, with a zero command before the first one.
std::vector<CommandSample> saturatedCommands(const std::vector<CommandSample>& in, const ThrusterLayout& layout,
                                             double before) {
  std::vector<CommandSample> out;
  out.reserve(in.size() + 1);
  out.push_back({std::min(before, in.empty() ? before : in.front().t) - 1.0, Thrusts{}});
  for (const auto& c : in) out.push_back({c.t, layout.saturate(c.thrust)});
  return out;
}

// The thrust of a first-order lag (time constant tau) following zero-order-held commands,
// evaluated at non-decreasing times: exact between command changes.
template <class T>
class LagTrack {
 public:
  LagTrack(const std::vector<CommandSample>& cmds, double start, const T& tau) : c_(cmds), tau_(tau), now_(start) {
    k_ = static_cast<std::size_t>(
        std::upper_bound(c_.begin(), c_.end(), start, [](double t, const CommandSample& c) { return t < c.t; }) -
        c_.begin());
    k_ = k_ == 0 ? 0 : k_ - 1;
    for (int j = 0; j < kThrusterCount; ++j) f_[j] = T(c_[k_].thrust[static_cast<std::size_t>(j)]);
  }

  /// The thrusts at time t >= the previous call's.
  const std::array<T, kThrusterCount>& at(double t) {
    using std::exp;
    while (k_ + 1 < c_.size() && c_[k_ + 1].t <= t) {
      relax(c_[k_ + 1].t);
      ++k_;
    }
    relax(t);
    return f_;
  }

 private:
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

// One multiple-shooting window: integrate from its free initial velocity nu0; residuals are the
// weighted differences to the measured velocities at every sample of the window.
struct WindowResidual {
  const Recording* rec;
  const std::vector<CommandSample>* cmds;
  Allocation B;
  std::size_t first, last;  // odom sample range [first, last]
  std::array<double, 3> weight;

  template <class T>
  bool operator()(const T* theta, const T* nu0, T* res) const {
    const ModelParams<T> p = modelFrom(theta);
    const auto& o = rec->odom;
    LagTrack<T> lag(*cmds, o[first].t - kHistoryS, theta[9]);
    T nu[3] = {nu0[0], nu0[1], nu0[2]};
    std::size_t n = 0;
    for (std::size_t i = first;; ++i) {
      res[n++] = (nu[0] - o[i].u) * weight[0];
      res[n++] = (nu[1] - o[i].v) * weight[1];
      res[n++] = (nu[2] - o[i].r) * weight[2];
      if (i == last) break;
      stepVelocity(p, nu, lag, B, o[i].t, o[i + 1].t - o[i].t);
    }
    return true;
  }
};

VesselParams vesselFrom(const double* th) {
  VesselParams v;
  v.m11 = th[0];
  v.m22 = th[1];
  v.m33 = th[2];
  v.d11 = th[3];
  v.d22 = th[4];
  v.d33 = th[5];
  v.d11q = th[6];
  v.d22q = th[7];
  v.d33q = th[8];
  return v;
}

double rms(double sum_sq, std::size_t n) { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }

std::string fmtd(double v, int digits = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// The forces (X, Y, N) at the odometry times with a given lag, for the checks and the guess.
std::vector<BodyForce> forcesAt(const Recording& rec, const std::vector<CommandSample>& cmds,
                                const ThrusterLayout& layout, double tau) {
  const Allocation B(layout);
  LagTrack<double> lag(cmds, rec.odom.front().t - kHistoryS, tau);
  std::vector<BodyForce> f;
  f.reserve(rec.odom.size());
  for (const auto& o : rec.odom) f.push_back(bodyForce(B, lag.at(o.t)));
  return f;
}

// Equation error: M nu_dot + C nu + D nu = tau is linear in the nine parameters; accelerations
// from central differences over +-k samples (velocities averaged over the same span).
std::array<double, 9> equationErrorGuess(const Recording& rec, const std::vector<BodyForce>& f, std::size_t end,
                                         bool quadratic) {
  const auto& o = rec.odom;
  const std::size_t k = 5;
  std::vector<std::array<double, 10>> rows;  // 9 regressors + the force
  for (std::size_t i = k; i + k < end; ++i) {
    const double dt = o[i + k].t - o[i - k].t;
    if (dt <= 0.0) continue;
    double u = 0, v = 0, r = 0;
    for (std::size_t j = i - k; j <= i + k; ++j) {
      u += o[j].u;
      v += o[j].v;
      r += o[j].r;
    }
    const double n = 2.0 * k + 1.0;
    u /= n;
    v /= n;
    r /= n;
    const double ud = (o[i + k].u - o[i - k].u) / dt, vd = (o[i + k].v - o[i - k].v) / dt,
                 rd = (o[i + k].r - o[i - k].r) / dt;
    const double q = quadratic ? 1.0 : 0.0;
    // columns: m11 m22 m33 d11 d22 d33 d11q d22q d33q
    rows.push_back({ud, -v * r, 0, u, 0, 0, q * std::abs(u) * u, 0, 0, f[i].X});
    rows.push_back({u * r, vd, 0, 0, v, 0, 0, q * std::abs(v) * v, 0, f[i].Y});
    rows.push_back({-u * v, u * v, rd, 0, 0, r, 0, 0, q * std::abs(r) * r, f[i].N});
  }
  // Rows of one axis share units; scale each axis to unit force RMS so none dominates. Then the
  // normal equations (9 x 9), solved by Gaussian elimination with partial pivoting; a column
  // the data leaves empty (e.g. quadratic damping held) gets 0.
  double scale[3] = {1.0, 1.0, 1.0};
  for (int axis = 0; axis < 3; ++axis) {
    double ss = 0.0;
    std::size_t n = 0;
    for (std::size_t i = static_cast<std::size_t>(axis); i < rows.size(); i += 3, ++n) ss += rows[i][9] * rows[i][9];
    if (ss > 0.0 && n > 0) scale[axis] = 1.0 / std::sqrt(ss / static_cast<double>(n));
  }
  double N[9][10] = {};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double w = scale[i % 3] * scale[i % 3];
    for (int r = 0; r < 9; ++r) {
      for (int c = 0; c < 10; ++c) N[r][c] += w * rows[i][static_cast<std::size_t>(r)] * rows[i][static_cast<std::size_t>(c)];
    }
  }
  // Gauss-Jordan: each pivot clears its column from every other row, so at the end a pivot row
  // holds only its own column among the pivot columns (empty columns keep x = 0).
  double x[9] = {};
  double largest = 0.0;
  for (int r = 0; r < 9; ++r) largest = std::max(largest, std::abs(N[r][r]));
  bool used[9] = {};
  int pivot_of[9];
  for (int c = 0; c < 9; ++c) {
    pivot_of[c] = -1;
    int piv = -1;
    for (int r = 0; r < 9; ++r) {
      if (!used[r] && (piv < 0 || std::abs(N[r][c]) > std::abs(N[piv][c]))) piv = r;
    }
    if (piv < 0 || std::abs(N[piv][c]) <= 1e-12 * largest) continue;  // an empty column
    used[piv] = true;
    pivot_of[c] = piv;
    for (int r = 0; r < 9; ++r) {
      if (r == piv || N[r][c] == 0.0) continue;
      const double ratio = N[r][c] / N[piv][c];
      for (int col = 0; col < 10; ++col) N[r][col] -= ratio * N[piv][col];
    }
  }
  for (int c = 0; c < 9; ++c) {
    if (pivot_of[c] >= 0) x[c] = N[pivot_of[c]][9] / N[pivot_of[c]][c];
  }
  std::array<double, 9> out{};
  for (int c = 0; c < 9; ++c) out[static_cast<std::size_t>(c)] = std::isfinite(x[c]) ? x[c] : 0.0;
  return out;
}

void checkInput(const Recording& rec, const IdentifyOptions& opt) {
  if (rec.odom.size() < 50) {
    throw InsufficientData("the recording has " + std::to_string(rec.odom.size()) +
                           " odometry samples (/odom): at least 50 are needed");
  }
  if (rec.commands.empty()) throw InsufficientData("the recording has no thrust commands (/cmd_thrust)");
  for (std::size_t i = 1; i < rec.odom.size(); ++i) {
    if (!(rec.odom[i].t > rec.odom[i - 1].t)) {
      throw std::invalid_argument("odometry sample " + std::to_string(i) + " at t = " + fmtd(rec.odom[i].t, 9) +
                                  " s: expected times increasing");
    }
  }
  for (std::size_t i = 1; i < rec.commands.size(); ++i) {
    if (rec.commands[i].t < rec.commands[i - 1].t) {
      throw std::invalid_argument("command " + std::to_string(i) + ": expected times non-decreasing");
    }
  }
  const double duration = rec.odom.back().t - rec.odom.front().t;
  if (duration < opt.min_duration_s) {
    throw InsufficientData("the recording covers " + fmtd(duration) + " s of odometry: at least " +
                           fmtd(opt.min_duration_s) + " s are needed (identify.min_duration_s)");
  }
}

// Each axis must be driven (its force varies) and must move.
void checkExcitation(const Recording& rec, const std::vector<BodyForce>& f, std::size_t end,
                     const ThrusterLayout& layout, const IdentifyOptions& opt) {
  const Allocation B(layout);
  for (int axis = 0; axis < 3; ++axis) {
    double range = 0.0;
    for (int j = 0; j < kThrusterCount; ++j) {
      const auto& t = layout.thrusters[static_cast<std::size_t>(j)];
      range += std::abs(B(axis, j)) * std::max(std::abs(t.f_min), std::abs(t.f_max));
    }
    double mean = 0.0, speed_sq = 0.0;
    for (std::size_t i = 0; i < end; ++i) {
      mean += axis == 0 ? f[i].X : axis == 1 ? f[i].Y : f[i].N;
      const double s = axis == 0 ? rec.odom[i].u : axis == 1 ? rec.odom[i].v : rec.odom[i].r;
      speed_sq += s * s;
    }
    mean /= static_cast<double>(end);
    double var = 0.0;
    for (std::size_t i = 0; i < end; ++i) {
      const double x = (axis == 0 ? f[i].X : axis == 1 ? f[i].Y : f[i].N) - mean;
      var += x * x;
    }
    const double sd = std::sqrt(var / static_cast<double>(end));
    const char* unit = axis == 2 ? " N m" : " N";
    if (sd < opt.min_force_fraction * range) {
      throw InsufficientData(std::string("no excitation in ") + kAxisName[axis] + ": the commanded " +
                             (axis == 0 ? "X" : axis == 1 ? "Y" : "N") + " force varies by " + fmtd(sd) + unit +
                             " (standard deviation), at least " + fmtd(opt.min_force_fraction * range) + unit +
                             " are needed (identify.min_force_fraction x the thrusters' range " + fmtd(range) +
                             unit + "); drive the vessel through surge, sway and yaw (launch_scripts/identify_vessel.sh)");
    }
    const double speed = rms(speed_sq, end);
    if (speed < opt.min_speed) {
      throw InsufficientData(std::string("no motion in ") + kAxisName[axis] + ": the " +
                             (axis == 0 ? "surge speed u" : axis == 1 ? "sway speed v" : "yaw rate r") + " is " +
                             fmtd(speed) + (axis == 2 ? " rad/s" : " m/s") + " RMS, at least " + fmtd(opt.min_speed) +
                             " needed (identify.min_speed)");
    }
  }
}

}  // namespace

std::vector<Thrusts> laggedThrust(const std::vector<CommandSample>& commands, const ThrusterLayout& thrusters,
                                  double tau, const std::vector<double>& t) {
  const auto cmds = saturatedCommands(commands, thrusters, t.empty() ? 0.0 : t.front());
  LagTrack<double> lag(cmds, cmds.front().t, std::max(tau, 1e-6));
  std::vector<Thrusts> out;
  out.reserve(t.size());
  for (double x : t) {
    const auto& f = lag.at(x);
    out.push_back({f[0], f[1], f[2], f[3]});
  }
  return out;
}

std::vector<VelocitySample> predictFreeRun(const Recording& rec, const ThrusterLayout& thrusters,
                                           const VesselParams& vessel, double tau, std::size_t first,
                                           std::size_t last) {
  const auto cmds = saturatedCommands(rec.commands, thrusters, rec.odom.front().t - kHistoryS);
  const Allocation B(thrusters);
  const ModelParams<double> p{vessel.m11, vessel.m22, vessel.m33,  vessel.d11, vessel.d22,
                              vessel.d33, vessel.d11q, vessel.d22q, vessel.d33q};
  LagTrack<double> lag(cmds, cmds.front().t, std::max(tau, 1e-6));
  std::vector<VelocitySample> out;
  const auto& o = rec.odom;
  double nu[3] = {o[first].u, o[first].v, o[first].r};
  lag.at(o[first].t);
  for (std::size_t i = first; i <= last && i < o.size(); ++i) {
    if (i > first) stepVelocity(p, nu, lag, B, o[i - 1].t, o[i].t - o[i - 1].t);
    out.push_back({o[i].t, nu[0], nu[1], nu[2]});
  }
  return out;
}

IdentifyResult identifyVessel(const Recording& rec, const ThrusterLayout& thrusters, const IdentifyOptions& opt,
                              const VesselParams* initial) {
  const auto wall0 = std::chrono::steady_clock::now();
  checkInput(rec, opt);
  const auto& o = rec.odom;
  const double t0 = o.front().t, duration = o.back().t - t0;
  const double t_split = t0 + (1.0 - opt.holdout_fraction) * duration;
  std::size_t split = 0;
  while (split < o.size() && o[split].t < t_split) ++split;
  const auto cmds = saturatedCommands(rec.commands, thrusters, t0 - kHistoryS);
  const double tau0 = std::clamp(opt.initial_time_constant, 1e-3, kMaxTimeConstant);
  const auto forces = forcesAt(rec, cmds, thrusters, tau0);
  checkExcitation(rec, forces, split, thrusters, opt);

  IdentifyResult res;
  // The start: the user's values, else the equation-error guess (kept positive).
  std::array<double, kParameterCount> theta{};
  if (initial) {
    theta = {initial->m11, initial->m22, initial->m33, initial->d11,  initial->d22,
             initial->d33, initial->d11q, initial->d22q, initial->d33q, tau0};
  } else {
    const auto g = equationErrorGuess(rec, forces, split, opt.fit_quadratic_damping);
    for (int i = 0; i < 9; ++i) theta[static_cast<std::size_t>(i)] = g[static_cast<std::size_t>(i)];
    theta[9] = tau0;
  }
  for (int i = 0; i < 3; ++i) theta[static_cast<std::size_t>(i)] = std::max(theta[static_cast<std::size_t>(i)], 0.05);
  for (int i = 3; i < 9; ++i) theta[static_cast<std::size_t>(i)] = std::max(theta[static_cast<std::size_t>(i)], 0.0);
  if (!opt.fit_quadratic_damping) theta[6] = theta[7] = theta[8] = 0.0;

  // Residual weights: 1 / the velocity noise of each axis (from successive differences).
  std::array<double, 3> weight{};
  for (int axis = 0; axis < 3; ++axis) {
    double ss = 0.0, vs = 0.0;
    for (std::size_t i = 1; i < split; ++i) {
      const double a = axis == 0 ? o[i].u : axis == 1 ? o[i].v : o[i].r;
      const double b = axis == 0 ? o[i - 1].u : axis == 1 ? o[i - 1].v : o[i - 1].r;
      ss += (a - b) * (a - b);
      vs += a * a;
    }
    const double noise = rms(ss, split - 1) / std::sqrt(2.0);
    weight[static_cast<std::size_t>(axis)] = 1.0 / std::max(noise, 1e-4 * std::max(rms(vs, split - 1), 1e-3));
  }

  ceres::Problem problem;
  std::vector<std::array<double, 3>> nu0;
  std::vector<std::pair<std::size_t, std::size_t>> windows;
  for (std::size_t a = 0; a + 5 < split;) {
    std::size_t b = a;
    while (b + 1 < split && o[b + 1].t - o[a].t <= opt.window_s) ++b;
    if (b - a >= 4) windows.emplace_back(a, b);
    a = b + 1;
  }
  nu0.reserve(windows.size());
  for (const auto& [a, b] : windows) {
    nu0.push_back({o[a].u, o[a].v, o[a].r});
    auto* fn = new WindowResidual{&rec, &cmds, Allocation(thrusters), a, b, weight};
    auto* cost = new ceres::AutoDiffCostFunction<WindowResidual, ceres::DYNAMIC, kParameterCount, 3>(
        fn, static_cast<int>(3 * (b - a + 1)));
    problem.AddResidualBlock(cost, new ceres::HuberLoss(opt.huber_delta), theta.data(), nu0.back().data());
  }
  if (windows.size() < 3) throw InsufficientData("the training part holds fewer than 3 windows of data");
  for (int i = 0; i < 3; ++i) problem.SetParameterLowerBound(theta.data(), i, 1e-3);
  for (int i = 3; i < 9; ++i) problem.SetParameterLowerBound(theta.data(), i, 0.0);
  problem.SetParameterLowerBound(theta.data(), 9, 1e-3);
  problem.SetParameterUpperBound(theta.data(), 9, kMaxTimeConstant);
  std::vector<int> fixed;
  if (!opt.fit_quadratic_damping) {
    for (int i = 6; i < 9; ++i) fixed.push_back(i);
  }
  if (!opt.fit_time_constant) fixed.push_back(9);
  if (!fixed.empty()) problem.SetManifold(theta.data(), new ceres::SubsetManifold(kParameterCount, fixed));

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = 2;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.iterations = static_cast<int>(summary.iterations.size());
  res.windows = static_cast<int>(windows.size());

  for (int i = 0; i < kParameterCount; ++i) {
    res.value[static_cast<std::size_t>(i)] = theta[static_cast<std::size_t>(i)];
    res.fitted[static_cast<std::size_t>(i)] = std::find(fixed.begin(), fixed.end(), i) == fixed.end();
    res.stddev[static_cast<std::size_t>(i)] = std::numeric_limits<double>::quiet_NaN();
  }
  // Standard deviations: Ceres' covariance of theta (the window states marginalised), scaled by
  // the residual variance (the weights are only relative).
  {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    co.min_reciprocal_condition_number = 1e-14;
    co.num_threads = 2;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{theta.data(), theta.data()}};
    if (cov.Compute(blocks, &problem)) {
      double c[kParameterCount * kParameterCount];
      if (cov.GetCovarianceBlockInTangentSpace(theta.data(), theta.data(), c)) {
        const double dof = std::max(1.0, static_cast<double>(summary.num_residuals - summary.num_parameters));
        const double s2 = 2.0 * summary.final_cost / dof;
        int k = 0;
        for (int i = 0; i < kParameterCount; ++i) {
          if (!res.fitted[static_cast<std::size_t>(i)]) {
            res.stddev[static_cast<std::size_t>(i)] = 0.0;
            continue;
          }
          const int tangent = static_cast<int>(kParameterCount - fixed.size());
          res.stddev[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.0, c[k * tangent + k] * s2));
          ++k;
        }
      }
    }
  }
  res.vessel = vesselFrom(theta.data());
  res.time_constant = theta[9];
  res.train_s = split > 0 ? o[split - 1].t - t0 : 0.0;
  res.holdout_s = o.back().t - (split < o.size() ? o[split].t : o.back().t);

  for (int i = 0; i < kParameterCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!res.fitted[k]) continue;
    const double v = res.value[k], sd = res.stddev[k];
    if (!std::isfinite(sd)) {
      res.warnings.push_back(std::string(kParameterNames[k]) + ": no standard deviation (the covariance is singular): "
                                                              "the data cannot tell it apart from the others");
    } else if (i >= 6 && i < 9 && v < 2.0 * sd) {
      res.warnings.push_back(std::string(kParameterNames[k]) + " = " + fmtd(v) + " +- " + fmtd(sd) +
                             ": not distinguishable from 0 (linear damping may be enough on this axis)");
    } else if ((i < 6 || i == 9) && sd > 0.1 * std::abs(v)) {
      res.warnings.push_back(std::string(kParameterNames[k]) + " = " + fmtd(v) + " +- " + fmtd(sd) + " (" +
                             fmtd(100.0 * sd / std::abs(v), 2) +
                             " %): poorly identified; record a longer or richer excitation");
    }
  }

  // The held-out part: one-step and free-run prediction errors, and the velocities' own scale.
  const std::size_t n = o.size();
  if (split + 2 < n) {
    double su = 0, sv = 0, sr = 0, fu = 0, fv = 0, fr = 0, vu = 0, vv = 0, vr = 0;
    std::size_t n1 = 0, nf = 0;
    const Allocation B(thrusters);
    const ModelParams<double> p{theta[0], theta[1], theta[2], theta[3], theta[4],
                                theta[5], theta[6], theta[7], theta[8]};
    LagTrack<double> lag(cmds, o[split].t - kHistoryS, res.time_constant);
    for (std::size_t i = split; i + 1 < n; ++i) {
      double nu[3] = {o[i].u, o[i].v, o[i].r};
      stepVelocity(p, nu, lag, B, o[i].t, o[i + 1].t - o[i].t);
      su += (nu[0] - o[i + 1].u) * (nu[0] - o[i + 1].u);
      sv += (nu[1] - o[i + 1].v) * (nu[1] - o[i + 1].v);
      sr += (nu[2] - o[i + 1].r) * (nu[2] - o[i + 1].r);
      ++n1;
    }
    for (std::size_t a = split; a + 1 < n;) {
      std::size_t b = a;
      while (b + 1 < n && o[b + 1].t - o[a].t <= opt.free_run_s) ++b;
      const auto pred = predictFreeRun(rec, thrusters, res.vessel, res.time_constant, a, b);
      for (std::size_t i = 0; i < pred.size(); ++i) {
        const auto& m = o[a + i];
        fu += (pred[i].u - m.u) * (pred[i].u - m.u);
        fv += (pred[i].v - m.v) * (pred[i].v - m.v);
        fr += (pred[i].r - m.r) * (pred[i].r - m.r);
        vu += m.u * m.u;
        vv += m.v * m.v;
        vr += m.r * m.r;
        ++nf;
      }
      a = b + 1;
    }
    res.one_step = {rms(su, n1), rms(sv, n1), rms(sr, n1)};
    res.free_run = {rms(fu, nf), rms(fv, nf), rms(fr, nf)};
    res.velocity_rms = {rms(vu, nf), rms(vv, nf), rms(vr, nf)};
    const double fe[3] = {res.free_run.u, res.free_run.v, res.free_run.r};
    const double sc[3] = {res.velocity_rms.u, res.velocity_rms.v, res.velocity_rms.r};
    for (int axis = 0; axis < 3; ++axis) {
      if (fe[axis] > 0.3 * sc[axis]) {
        res.warnings.push_back(std::string("the model predicts ") + kAxisName[axis] + " poorly on the held-out data (" +
                               fmtd(fe[axis]) + " RMS against " + fmtd(sc[axis]) +
                               " of motion): check the thruster geometry (thrusters.t<i>.x, y, angle) and the "
                               "thrust sign convention, or unmodelled disturbances");
      }
    }
  }
  res.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace berth::identify
