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

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace bi = berth::identify;
using berth::ThrusterLayout;
using berth::Thrusts;
using berth::VesselParams;
using berth::VesselState;

namespace {

VesselParams userVessel() {
  VesselParams v;
  v.m11 = 16.0;
  v.m22 = 30.0;
  v.m33 = 2.1;
  v.d11 = 7.5;
  v.d22 = 11.0;
  v.d33 = 1.8;
  v.d11q = 3.0;
  v.d22q = 6.0;
  v.d33q = 0.4;
  return v;
}

ThrusterLayout layoutWithLag(double tau) {
  ThrusterLayout l = ThrusterLayout::vesselDefault();
  for (auto& t : l.thrusters) t.time_constant = tau;
  return l;
}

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

double relErr(double got, double want) { return std::abs(got - want) / std::abs(want); }

void expectWithin(const bi::IdentifyResult& r, const VesselParams& v, double tau, double tol) {
  const double truth[bi::kParameterCount] = {v.m11, v.m22, v.m33, v.d11, v.d22, v.d33, v.d11q, v.d22q, v.d33q, tau};
  for (int i = 0; i < bi::kParameterCount; ++i) {
    EXPECT_LT(relErr(r.value[static_cast<std::size_t>(i)], truth[i]), tol)
        << bi::kParameterNames[static_cast<std::size_t>(i)] << " = " << r.value[static_cast<std::size_t>(i)]
        << ", truth " << truth[i];
  }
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
// CDR bytes as the wire has them (little-endian, alignment from the end of the 4-byte header).
struct CdrOut {
  std::vector<std::uint8_t> b{0, 1, 0, 0};
  template <class T>
  void put(T v) {
    while ((b.size() - 4) % sizeof(T)) b.push_back(0);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
  }
  void str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
};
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
