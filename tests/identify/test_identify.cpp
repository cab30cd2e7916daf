// berth_identify_lib without DDS and without the simulator: recordings made here with the one
// vessel model (berth/core/vessel_model.hpp, RK4 at 0.01 s) and the thruster lag, driven by the
// excitation manoeuvre in closed loop, as berth_sim and berth_excite do it.
#include "berth/core/cdr_reader.hpp"
#include "berth/core/parameters.hpp"
#include "berth/core/rng.hpp"
#include "berth/core/vessel_config.hpp"
#include "berth/identify/excitation.hpp"
#include "berth/identify/identify.hpp"
#include "berth/identify/recording.hpp"
#include "cdr_out.hpp"
#include "test_vessels.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

namespace bi = berth::identify;
using berth::ThrusterLayout;
using berth::Thrusts;
using berth::VesselParams;
using berth::VesselState;
using berth::identify_test::CdrOut;
using berth::identify_test::layoutWithLag;
using berth::identify_test::relErr;
using berth::identify_test::userVessel;

namespace {

struct Noise {
  double velocity = 0.0, yaw_rate = 0.0;
};

// A recording as berth_sim + berth_excite make it: commands every 0.1 s from the excitation
// (closed loop on the true state), physics at 0.01 s, odometry at 50 Hz with optional noise.
// `axes` scales the excitation's demanded force per axis (0: that axis not excited).
bi::Recording record(const VesselParams& vessel, const ThrusterLayout& layout, double seconds, Noise noise = {},
                     std::uint64_t seed = 7, std::array<double, 3> axes = {1.0, 1.0, 1.0}) {
  bi::ExcitationConfig ec;
  ec.seed = seed;
  bi::Excitation ex(ec, layout);
  berth::Rng rng(seed, 99);
  bi::Recording rec;
  VesselState s{0, 0, 0, 0, 0, 0};
  Thrusts actual{}, cmd{};
  const double dt = 0.01;
  const auto B = layout.allocationMatrix();
  for (int k = 0; k <= static_cast<int>(seconds / dt + 0.5); ++k) {
    const double t = k * dt;
    if (k % 10 == 0) {
      cmd = ex.command(t, s);
      if (axes != std::array<double, 3>{1.0, 1.0, 1.0}) {
        // Keep only the wanted axes of the allocated force (least-norm re-allocation).
        const Eigen::Vector4d f(cmd[0], cmd[1], cmd[2], cmd[3]);
        Eigen::Vector3d tau = B * f;
        for (int a = 0; a < 3; ++a) tau(a) *= axes[static_cast<std::size_t>(a)];
        const Eigen::Matrix3d BBt = B * B.transpose();
        const Eigen::Vector4d g = B.transpose() * BBt.inverse() * tau;
        cmd = {g(0), g(1), g(2), g(3)};
      }
      rec.commands.push_back({t, cmd});
    }
    if (k % 2 == 0) {
      rec.odom.push_back({t, s.u + noise.velocity * rng.normal(), s.v + noise.velocity * rng.normal(),
                          s.r + noise.yaw_rate * rng.normal()});
    }
    layout.updateActual(actual, cmd, dt);
    berth::vesselStepRk4(vessel, s, layout.toBodyForce(actual), dt);
  }
  return rec;
}

void expectWithin(const bi::IdentifyResult& r, const VesselParams& v, double tau, double tol) {
  const double truth[bi::kParameterCount] = {v.m11, v.m22, v.m33, v.d11, v.d22, v.d33, v.d11q, v.d22q, v.d33q, tau};
  berth::identify_test::expectParametersWithin(r, truth, bi::kParameterCount, tol);
}

}  // namespace

TEST(Identify, EveryParameterWithinFivePercentWithoutNoise) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(v, layout, 120.0);
  const auto r = bi::identifyVessel(rec, layout);
  expectWithin(r, v, 0.15, 0.05);
  EXPECT_LT(r.free_run.u, 0.01);
  EXPECT_LT(r.free_run.v, 0.01);
  EXPECT_GT(r.velocity_rms.u, 0.1) << "the held-out part moves";
  for (int i = 0; i < bi::kParameterCount; ++i) EXPECT_TRUE(std::isfinite(r.stddev[static_cast<std::size_t>(i)]));
}

TEST(Identify, EveryParameterWithinTenPercentWithOdometryNoiseAndTheSigmasCoverTheErrors) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(v, layout, 120.0, {0.02, 0.3 * M_PI / 180.0});
  const auto r = bi::identifyVessel(rec, layout);
  expectWithin(r, v, 0.15, 0.10);
  const double truth[bi::kParameterCount] = {v.m11, v.m22, v.m33, v.d11, v.d22, v.d33, v.d11q, v.d22q, v.d33q, 0.15};
  int covered = 0;
  for (int i = 0; i < bi::kParameterCount; ++i) {
    covered += std::abs(r.value[static_cast<std::size_t>(i)] - truth[i]) < 4.0 * r.stddev[static_cast<std::size_t>(i)];
  }
  EXPECT_GE(covered, 8) << "the standard deviations should mostly cover the errors (4 sigma)";
  // The noise is in the one-step error, not in the model: the one-step RMS is about the noise.
  EXPECT_NEAR(r.one_step.u, 0.02 * std::sqrt(2.0), 0.01);
}

TEST(Identify, TheDefaultVesselToo) {
  const VesselParams v;  // the paper's Roboat: no quadratic damping
  const auto layout = layoutWithLag(0.05);
  const auto rec = record(v, layout, 120.0, {}, 3);
  bi::IdentifyOptions opt;
  opt.fit_quadratic_damping = false;
  const auto r = bi::identifyVessel(rec, layout, opt);
  EXPECT_LT(relErr(r.vessel.m11, v.m11), 0.05);
  EXPECT_LT(relErr(r.vessel.m22, v.m22), 0.05);
  EXPECT_LT(relErr(r.vessel.m33, v.m33), 0.05);
  EXPECT_LT(relErr(r.vessel.d33, v.d33), 0.05);
  EXPECT_EQ(r.vessel.d11q, 0.0);
  EXPECT_FALSE(r.fitted[6]);
  EXPECT_EQ(r.stddev[6], 0.0);
}

TEST(Identify, RefusesARecordingWithoutSwayExcitation) {
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(userVessel(), layout, 60.0, {}, 7, {1.0, 0.0, 1.0});
  try {
    bi::identifyVessel(rec, layout);
    FAIL() << "identified from a recording without sway";
  } catch (const bi::InsufficientData& e) {
    EXPECT_NE(std::string(e.what()).find("no excitation in sway"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("identify.min_force_fraction"), std::string::npos) << e.what();
  }
}

TEST(Identify, RefusesTooShortOrEmptyRecordings) {
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(userVessel(), layout, 10.0);
  try {
    bi::identifyVessel(rec, layout);
    FAIL();
  } catch (const bi::InsufficientData& e) {
    EXPECT_NE(std::string(e.what()).find("at least 30 s"), std::string::npos) << e.what();
  }
  bi::Recording no_cmd = record(userVessel(), layout, 40.0);
  no_cmd.commands.clear();
  EXPECT_THROW(bi::identifyVessel(no_cmd, layout), bi::InsufficientData);
  bi::Recording few;
  EXPECT_THROW(bi::identifyVessel(few, layout), bi::InsufficientData);
  bi::Recording backwards = record(userVessel(), layout, 40.0);
  std::swap(backwards.odom[10], backwards.odom[11]);
  EXPECT_THROW(bi::identifyVessel(backwards, layout), std::invalid_argument);
}

TEST(Excitation, IsSeededBoundedAndStaysInItsSafeArea) {
  const auto layout = layoutWithLag(0.15);
  bi::ExcitationConfig ec;
  ec.radius = 8.0;
  bi::Excitation a(ec, layout), b(ec, layout);
  ec.seed = 2;
  bi::Excitation c(ec, layout);
  VesselState s{5, -3, 0.3, 0, 0, 0};
  Thrusts actual{};
  double max_dist = 0.0;
  bool differs = false;
  for (int k = 0; k < 6000; ++k) {  // 600 s
    const double t = k * 0.1;
    const Thrusts fa = a.command(t, s), fb = b.command(t, s), fc = c.command(t, s);
    ASSERT_EQ(fa, fb) << "same seed, same state: same command";
    differs = differs || fa != fc;
    for (int j = 0; j < 4; ++j) {
      ASSERT_LE(fa[static_cast<std::size_t>(j)], layout.thrusters[static_cast<std::size_t>(j)].f_max + 1e-9);
      ASSERT_GE(fa[static_cast<std::size_t>(j)], layout.thrusters[static_cast<std::size_t>(j)].f_min - 1e-9);
    }
    for (int i = 0; i < 10; ++i) {
      layout.updateActual(actual, fa, 0.01);
      berth::vesselStepRk4(VesselParams{}, s, layout.toBodyForce(actual), 0.01);
    }
    max_dist = std::max(max_dist, std::hypot(s.x - 5.0, s.y + 3.0));
    ASSERT_LT(std::hypot(s.u, s.v), 1.6) << "t = " << t;
  }
  EXPECT_TRUE(differs) << "another seed gives another manoeuvre";
  EXPECT_GT(max_dist, 4.0) << "the manoeuvre moves the vessel";
  EXPECT_LT(max_dist, 8.0 + 6.0) << "the safe area brings it back";
}

TEST(Excitation, RefusesALayoutThatCannotMoveEveryAxis) {
  ThrusterLayout l = ThrusterLayout::vesselDefault();
  for (auto& t : l.thrusters) {
    t.angle = 0.0;  // four surge thrusters
    t.y = 0.0;
  }
  EXPECT_THROW(bi::Excitation(bi::ExcitationConfig{}, l), std::invalid_argument);
}

TEST(IdentifyFiles, ParameterFilesLoadBackIntoTheModel) {
  bi::IdentifyResult r;
  r.vessel = userVessel();
  r.time_constant = 0.123;
  berth::params::Parameters sim("berth_sim");
  sim.loadString(bi::parameterFileYaml(r, "berth_sim", "", "a test"), "identified_sim.yaml");
  const auto s = berth::vesselModelConfigFromParameters(sim, "", {});
  EXPECT_DOUBLE_EQ(s.vessel.m22, 30.0);
  EXPECT_DOUBLE_EQ(s.vessel.d33q, 0.4);
  EXPECT_DOUBLE_EQ(s.thrusters.thrusters[3].time_constant, 0.123);
  berth::params::Parameters mppi("berth_mppi");
  mppi.loadString(bi::parameterFileYaml(r, "berth_mppi", "model.", "a test"), "identified_mppi.yaml");
  const auto m = berth::vesselModelConfigFromParameters(mppi, "model.", {});
  EXPECT_DOUBLE_EQ(m.vessel.m11, 16.0);
  EXPECT_DOUBLE_EQ(m.thrusters.thrusters[0].time_constant, 0.123);
}

namespace {
}  // namespace

TEST(IdentifyFiles, DecodesOdometryTwistAndThrustCommandAndNamesTheBrokenField) {
  CdrOut o;
  o.put<std::int32_t>(12);
  o.put<std::uint32_t>(500000000);
  o.str("map");
  o.str("base_link");
  for (int i = 0; i < 7 + 36; ++i) o.put<double>(0.0);
  o.put<double>(0.5);   // linear x
  o.put<double>(-0.25);  // linear y
  o.put<double>(0.0);
  o.put<double>(0.0);
  o.put<double>(0.0);
  o.put<double>(0.125);  // angular z
  for (int i = 0; i < 36; ++i) o.put<double>(0.0);
  const auto s = bi::decodeOdometryTwistCdr(o.b.data(), o.b.size());
  EXPECT_DOUBLE_EQ(s.t, 12.5);
  EXPECT_DOUBLE_EQ(s.u, 0.5);
  EXPECT_DOUBLE_EQ(s.v, -0.25);
  EXPECT_DOUBLE_EQ(s.r, 0.125);
  try {
    bi::decodeOdometryTwistCdr(o.b.data(), 4 + 8 + 8 + 16 + 7 * 8 + 36 * 8 + 8);
    FAIL();
  } catch (const berth::CdrDecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("twist.twist.linear.y"), std::string::npos) << e.what();
  }
  CdrOut c;
  c.put<std::int32_t>(3);
  c.put<std::uint32_t>(100000000);
  c.str("base_link");
  c.put<std::uint64_t>(31);
  for (double f : {1.0, -2.0, 3.0, -4.0}) c.put<double>(f);
  c.put<std::uint8_t>(0);
  c.put<double>(0.0);
  c.put<float>(1.0f);
  const auto cmd = bi::decodeThrustCommandCdr(c.b.data(), c.b.size());
  EXPECT_DOUBLE_EQ(cmd.t, 3.1);
  EXPECT_EQ(cmd.thrust, (Thrusts{1.0, -2.0, 3.0, -4.0}));
  EXPECT_THROW(bi::decodeThrustCommandCdr(c.b.data(), 30), berth::CdrDecodeError);
}

// --- the warnings (issue #17: "warns when the data cannot identify a parameter") ---------------

namespace {

/// The warnings about parameter `name` (they start "name = ..." or "name: ...").
std::vector<std::string> warningsAbout(const bi::IdentifyResult& r, const std::string& name) {
  std::vector<std::string> out;
  for (const auto& w : r.warnings) {
    if (w.rfind(name + " = ", 0) == 0 || w.rfind(name + ": ", 0) == 0) out.push_back(w);
  }
  return out;
}

/// The warnings about the held-out free run of `axis` ("surge", "sway", "yaw").
std::vector<std::string> freeRunWarnings(const bi::IdentifyResult& r, const std::string& axis) {
  std::vector<std::string> out;
  for (const auto& w : r.warnings) {
    if (w.rfind("the model predicts " + axis + " poorly", 0) == 0) out.push_back(w);
  }
  return out;
}

// The sway force of the weak-sway recordings, as a fraction of the excitation's (0.1 is refused).
constexpr double kWeakSway = 0.13;

std::string allWarnings(const bi::IdentifyResult& r) {
  std::string s = std::to_string(r.warnings.size()) + " warning(s):";
  for (const auto& w : r.warnings) s += "\n  " + w;
  s += "\nvalues +- std dev:";
  for (int i = 0; i < bi::kParameterCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    s += "\n  " + std::string(bi::kParameterNames[k]) + " " + std::to_string(r.value[k]) + " +- " +
         std::to_string(r.stddev[k]);
  }
  s += "\nfree run (u v r): " + std::to_string(r.free_run.u) + " " + std::to_string(r.free_run.v) + " " +
       std::to_string(r.free_run.r) + " of " + std::to_string(r.velocity_rms.u) + " " +
       std::to_string(r.velocity_rms.v) + " " + std::to_string(r.velocity_rms.r);
  return s;
}

}  // namespace

// A recording that excites every axis (120 s, with and without odometry noise): no warning at all.
TEST(IdentifyWarnings, NoneWhenEveryAxisIsWellExcited) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  for (const Noise noise : {Noise{}, Noise{0.02, 0.3 * M_PI / 180.0}}) {
    const auto r = bi::identifyVessel(record(v, layout, 120.0, noise), layout);
    EXPECT_TRUE(r.warnings.empty()) << "noise " << noise.velocity << ": " << allWarnings(r);
  }
}

// Sway driven at 13 % of the excitation (just above the refusal threshold, so the fit runs), 60 s
// with odometry noise: the quadratic sway damping, which slow sway cannot show, gets the 2 sigma
// remark; d11q (2.92 +- 0.66, 23 %: the 10 % rule, which before the fix skipped quadratic damping)
// is reported as poorly identified; no other parameter gets a warning. (Seed 7; on other seeds of
// this recording d22q comes out 20-45 % off and gets the 10 % warning:
// NoParameterFarOffWithoutAWarningWhenSwayIsWeak.)
TEST(IdentifyWarnings, WeakSwayExcitationWarnsAboutTheQuadraticSwayDampingOnly) {
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(userVessel(), layout, 60.0, {0.02, 0.3 * M_PI / 180.0}, 7, {1.0, kWeakSway, 1.0});
  const auto r = bi::identifyVessel(rec, layout);
  const std::string why = allWarnings(r);
  const auto d22q = warningsAbout(r, "d22q");
  ASSERT_EQ(d22q.size(), 1u) << why;
  EXPECT_NE(d22q[0].find("not distinguishable from 0 (linear damping may be enough on this axis)"), std::string::npos)
      << d22q[0];
  const auto d11q = warningsAbout(r, "d11q");
  ASSERT_EQ(d11q.size(), 1u) << why;
  EXPECT_NE(d11q[0].find(" %): poorly identified"), std::string::npos) << d11q[0];
  EXPECT_EQ(r.warnings.size(), 2u) << why;
  for (const char* good : {"m11", "m22", "m33", "d11", "d22", "d33", "d33q", "time_constant"}) {
    EXPECT_TRUE(warningsAbout(r, good).empty()) << good << "\n" << why;
  }
}

// The same weak sway in a shorter, noisier recording (40 s, sigma 4 cm/s, 0.6 deg/s): the linear
// sway damping's standard deviation exceeds 10 % and it is reported as poorly identified; the
// masses and the yaw parameters, which the data pin down, get no warning.
TEST(IdentifyWarnings, StdDevOverTenPercentIsReportedAsPoorlyIdentified) {
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(userVessel(), layout, 40.0, {0.04, 0.6 * M_PI / 180.0}, 7, {1.0, 0.12, 1.0});
  const auto r = bi::identifyVessel(rec, layout);
  const std::string why = allWarnings(r);
  const auto d22 = warningsAbout(r, "d22");
  ASSERT_EQ(d22.size(), 1u) << why;
  EXPECT_NE(d22[0].find(" %): poorly identified; record a longer or richer excitation"), std::string::npos) << d22[0];
  EXPECT_GT(r.stddev[4], 0.1 * r.value[4]) << why;
  for (const char* good : {"m11", "m22", "m33", "d33", "d33q", "time_constant"}) {
    EXPECT_TRUE(warningsAbout(r, good).empty()) << good << "\n" << why;
  }
}
// A vessel without quadratic sway damping: the fitted d22q is within 2 sigma of 0 and says so
// (linear damping may be enough); d11q and d33q, which the vessel has, get no warning.
TEST(IdentifyWarnings, QuadraticDampingTheVesselLacksIsWithinTwoSigmaOfZero) {
  auto v = userVessel();
  v.d22q = 0.0;
  const auto layout = layoutWithLag(0.15);
  const auto r = bi::identifyVessel(record(v, layout, 120.0, {0.02, 0.3 * M_PI / 180.0}), layout);
  const std::string why = allWarnings(r);
  const auto d22q = warningsAbout(r, "d22q");
  ASSERT_EQ(d22q.size(), 1u) << why;
  EXPECT_NE(d22q[0].find("not distinguishable from 0 (linear damping may be enough on this axis)"), std::string::npos)
      << d22q[0];
  EXPECT_TRUE(warningsAbout(r, "d11q").empty()) << why;
  EXPECT_TRUE(warningsAbout(r, "d33q").empty()) << why;
}

// The thruster geometry is the user's input, checked against the data: with the bow thruster
// wrongly placed at the stern (the yaw moment of the sway thrusters wrong) the held-out free run
// misses the yaw rate (the coupled surge and sway too) and the warning points at the geometry; the
// correct layout gives none (NoneWhenEveryAxisIsWellExcited).
TEST(IdentifyWarnings, WrongThrusterGeometryShowsInTheHeldOutFreeRun) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  const auto rec = record(v, layout, 120.0);
  ThrusterLayout wrong = layout;
  wrong.thrusters[2].x = -wrong.thrusters[2].x;  // sway_bow given at the stern
  const auto r = bi::identifyVessel(rec, wrong);
  const std::string why = allWarnings(r);
  const auto yaw = freeRunWarnings(r, "yaw");
  ASSERT_EQ(yaw.size(), 1u) << why;
  EXPECT_NE(yaw[0].find("check the thruster geometry (thrusters.t<i>.x, y, angle)"), std::string::npos) << yaw[0];
}

// --- found by these tests and fixed (identify.cpp, identify_holdout.cpp) --------------------------

namespace {

/// The parameters more than `tol` (relative) off the truth without a warning about them.
std::vector<std::string> silentlyOff(const bi::IdentifyResult& r, const VesselParams& v, double tau, double tol) {
  const double truth[bi::kParameterCount] = {v.m11, v.m22, v.m33, v.d11, v.d22, v.d33, v.d11q, v.d22q, v.d33q, tau};
  std::vector<std::string> out;
  for (int i = 0; i < bi::kParameterCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(relErr(r.value[k], truth[i]) <= tol) && warningsAbout(r, bi::kParameterNames[k]).empty()) {
      out.push_back(std::string(bi::kParameterNames[k]) + " = " + std::to_string(r.value[k]) + " for " +
                    std::to_string(truth[i]));
    }
  }
  return out;
}

}  // namespace

// Weak sway (13 %, 60 s, odometry noise) on other seeds: the quadratic damping comes out far off
// without a warning (seed 5: d22q 8.8 +- 1.9 for 6, d11q 1.97 +- 0.44 for 3; seed 1: d22q 4.7 +- 2.0).
// Was: a quadratic damping was checked only for "within 2 sigma of 0", never for a standard
// deviation over 10 %, which docs/identification.md promises for every parameter; now it is.
TEST(IdentifyWarnings, NoParameterFarOffWithoutAWarningWhenSwayIsWeak) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  for (const std::uint64_t seed : {1u, 2u, 5u, 6u, 7u, 9u}) {
    const auto r =
        bi::identifyVessel(record(v, layout, 60.0, {0.02, 0.3 * M_PI / 180.0}, seed, {1.0, kWeakSway, 1.0}), layout);
    const auto off = silentlyOff(r, v, 0.15, 0.2);
    EXPECT_TRUE(off.empty()) << "seed " << seed << ": more than 20 % off without a warning: " << off.front() << "\n"
                             << allWarnings(r);
  }
}

// A recording whose equation-error start makes the integration diverge (weak sway, 40 s, sigma
// 4 cm/s, 0.6 deg/s): Ceres stops at once ("Residual and Jacobian evaluation failed"), and
// identifyVessel goes on without looking at the solver's summary. Seed 2: SIGSEGV in Eigen's SVD
// (the covariance of NaN Jacobians). Seed 10: the unsolved start is returned as the fit (m22 1.76
// for 30, d22q 1382 for 6, every standard deviation 0, free-run errors NaN, one warning, about
// d11q): berth_identify wrote those parameter files and exited 0. Now: Ceres' summary is checked
// (usable, finite cost and parameters) and a failed fit is InsufficientData naming it (exit 2 in
// berth_identify); non-finite held-out errors are one too. Accepted: that error, or a fit that is
// finite and warns where it is off.
TEST(IdentifyWarnings, AFitThatCannotStartIsAnErrorNotACrashOrASilentFit) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  for (const std::uint64_t seed : {2u, 10u}) {
    const auto rec = record(v, layout, 40.0, {0.04, 0.6 * M_PI / 180.0}, seed, {1.0, 0.15, 1.0});
    EXPECT_EXIT(
        {
          int rc = 0;
          try {
            const auto r = bi::identifyVessel(rec, layout);
            bool finite = std::isfinite(r.free_run.u) && std::isfinite(r.free_run.v) && std::isfinite(r.free_run.r);
            for (int i = 0; i < bi::kParameterCount; ++i) {
              finite = finite && std::isfinite(r.value[static_cast<std::size_t>(i)]) &&
                       r.stddev[static_cast<std::size_t>(i)] > 0.0;
            }
            rc = finite && silentlyOff(r, v, 0.15, 0.2).empty() ? 0 : 1;
            if (rc) std::cerr << "a silent fit: " << allWarnings(r) << "\n";
          } catch (const bi::InsufficientData& e) {
            std::cerr << "refused: " << e.what() << "\n";
          }
          std::exit(rc);
        },
        ::testing::ExitedWithCode(0), "")
        << "seed " << seed;
  }
}

// With twice the odometry noise of the targets (sigma 4 cm/s, 0.6 deg/s), a well-excited 120 s
// recording is identified within 10 %, yet the held-out free-run check warns "check the thruster
// geometry" on some seeds: it compared the prediction with the noisy odometry, so the noise alone
// (4 cm/s against 0.10-0.15 m/s of held-out motion) passed its 30 % threshold. Now the noise
// (estimated from successive differences of the held-out odometry) is taken out of both sides.
TEST(IdentifyWarnings, NoGeometryWarningFromOdometryNoiseAlone) {
  const auto v = userVessel();
  const auto layout = layoutWithLag(0.15);
  for (const std::uint64_t seed : {4u, 11u, 12u}) {
    const auto r = bi::identifyVessel(record(v, layout, 120.0, {0.04, 0.6 * M_PI / 180.0}, seed), layout);
    const std::string why = allWarnings(r);
    expectWithin(r, v, 0.15, 0.10);
    for (const char* axis : {"surge", "sway", "yaw"}) {
      EXPECT_TRUE(freeRunWarnings(r, axis).empty()) << "seed " << seed << "\n" << why;
    }
  }
}
