// Before the fit (identify_model.hpp): the recording's checks (sizes, order, duration, each
// axis excited), the forces of the commands, the fit's start (the user's values or the
// equation-error guess) and the residual weights. Compiled for the baseline, as identify.cpp is.
#include "identify_model.hpp"

namespace berth::identify::detail {
namespace {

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

}  // namespace

void checkInput(const Recording& rec, const IdentifyOptions& opt) {
  if (rec.odom.size() < 50) {
    throw InsufficientData("the recording has " + std::to_string(rec.odom.size()) +
                           " odometry samples (/odom): at least 50 are needed");
  }
  if (rec.commands.empty()) {
    throw InsufficientData(rec.measured_thrust ? "the recording has no measured thrust samples (the thrust topic)"
                                               : "the recording has no thrust commands (/cmd_thrust)");
  }
  for (std::size_t i = 1; i < rec.odom.size(); ++i) {
    if (!(rec.odom[i].t > rec.odom[i - 1].t)) {
      throw std::invalid_argument("odometry sample " + std::to_string(i) + " at t = " + fmtd(rec.odom[i].t, 9) +
                                  " s: expected times increasing");
    }
  }
  for (std::size_t i = 1; i < rec.commands.size(); ++i) {
    if (rec.commands[i].t < rec.commands[i - 1].t) {
      throw std::invalid_argument(std::string(rec.measured_thrust ? "thrust sample " : "command ") +
                                  std::to_string(i) + ": expected times non-decreasing");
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
      throw InsufficientData(std::string("no excitation in ") + kAxisName[axis] + ": the " +
                             (rec.measured_thrust ? "measured " : "commanded ") +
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

std::vector<BodyForce> forcesAt(const Recording& rec, const std::vector<CommandSample>& cmds,
                                const ThrusterLayout& layout, double tau) {
  const Allocation B(layout);
  LagTrack<double> lag(cmds, rec.odom.front().t - kHistoryS, tau, rec.measured_thrust, driveCommands(rec));
  std::vector<BodyForce> f;
  f.reserve(rec.odom.size());
  for (const auto& o : rec.odom) f.push_back(bodyForce(B, lag.at(o.t)));
  return f;
}

std::array<double, kParameterCount> startParameters(const Recording& rec, const std::vector<BodyForce>& forces,
                                                    std::size_t split, double tau0, const IdentifyOptions& opt,
                                                    const VesselParams* initial) {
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
  return theta;
}

std::array<double, 3> residualWeights(const std::vector<VelocitySample>& o, std::size_t split) {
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
  return weight;
}

}  // namespace berth::identify::detail
