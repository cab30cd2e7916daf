// After the fit (identify_model.hpp): warnings on the parameters the data pins down poorly, and
// the held-out part's one-step and free-run prediction errors. Compiled for the baseline, as
// identify.cpp is.
#include "identify_model.hpp"

namespace berth::identify::detail {

constexpr double kFreeRunNoiseFactor = 2.0;

namespace {

// The odometry's own noise per axis over o[first, end), from successive differences (as the
// residual weights estimate it): 1 sigma, m/s, m/s, rad/s.
std::array<double, 3> velocityNoise(const std::vector<VelocitySample>& o, std::size_t first, std::size_t end) {
  std::array<double, 3> noise{};
  for (int axis = 0; axis < 3; ++axis) {
    double ss = 0.0;
    for (std::size_t i = first + 1; i < end; ++i) {
      const double a = axis == 0 ? o[i].u : axis == 1 ? o[i].v : o[i].r;
      const double b = axis == 0 ? o[i - 1].u : axis == 1 ? o[i - 1].v : o[i - 1].r;
      ss += (a - b) * (a - b);
    }
    noise[static_cast<std::size_t>(axis)] = rms(ss, end - first - 1) / std::sqrt(2.0);
  }
  return noise;
}

// The free-run check. The errors are measured against noisy odometry, so the noise is taken out
// of both sides (in quadrature: the measured sample's noise is in the error and in the motion's
// RMS; the measured start's noise is in the error once more). Non-finite errors (a model that
// diverges on the held-out data) are a failure, never a silent pass.
void warnAboutFreeRun(IdentifyResult& res, const std::array<double, 3>& noise) {
  const double fe[3] = {res.free_run.u, res.free_run.v, res.free_run.r};
  const double sc[3] = {res.velocity_rms.u, res.velocity_rms.v, res.velocity_rms.r};
  const double os[3] = {res.one_step.u, res.one_step.v, res.one_step.r};
  for (int axis = 0; axis < 3; ++axis) {
    if (!std::isfinite(fe[axis]) || !std::isfinite(os[axis])) {
      throw InsufficientData(std::string("the fitted model diverges on the held-out data (") + kAxisName[axis] +
                             " prediction error not finite): the recording does not pin the model down; record a "
                             "longer excitation that drives every axis harder");
    }
    const double s2 = noise[static_cast<std::size_t>(axis)] * noise[static_cast<std::size_t>(axis)];
    const double model_err = std::sqrt(std::max(0.0, fe[axis] * fe[axis] - kFreeRunNoiseFactor * s2));
    const double motion = std::sqrt(std::max(0.0, sc[axis] * sc[axis] - s2));
    if (model_err > 0.3 * motion) {
      res.warnings.push_back(std::string("the model predicts ") + kAxisName[axis] + " poorly on the held-out data (" +
                             fmtd(fe[axis]) + " RMS against " + fmtd(sc[axis]) + " of motion, odometry noise " +
                             fmtd(noise[static_cast<std::size_t>(axis)]) +
                             "): check the thruster geometry (thrusters.t<i>.x, y, angle) and the "
                             "thrust sign convention, or unmodelled disturbances");
    }
  }
}

}  // namespace

void warnAboutParameters(IdentifyResult& res) {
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
    } else if (sd > 0.1 * std::abs(v)) {  // every parameter, the quadratic damping included
      res.warnings.push_back(std::string(kParameterNames[k]) + " = " + fmtd(v) + " +- " + fmtd(sd) + " (" +
                             fmtd(100.0 * sd / std::abs(v), 2) +
                             " %): poorly identified; record a longer or richer excitation");
    }
  }
}

void evaluateHeldOut(const Recording& rec, const std::vector<CommandSample>& cmds, const ThrusterLayout& thrusters,
                     std::size_t split, const IdentifyOptions& opt, IdentifyResult& res) {
  const auto& o = rec.odom;
  const std::size_t n = o.size();
  if (split + 2 >= n) return;
  double su = 0, sv = 0, sr = 0, fu = 0, fv = 0, fr = 0, vu = 0, vv = 0, vr = 0;
  std::size_t n1 = 0, nf = 0;
  const Allocation B(thrusters);
  const ModelParams<double> p = modelFrom(res.value.data());
  LagTrack<double> lag(cmds, o[split].t - kHistoryS, res.time_constant, rec.measured_thrust, driveCommands(rec));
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
  warnAboutFreeRun(res, velocityNoise(o, split, n));
}

}  // namespace berth::identify::detail
