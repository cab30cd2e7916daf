#include "berth/identify/recording.hpp"

#include "berth/core/cdr_reader.hpp"
#include "berth/core/json_writer.hpp"
#include "berth/core/parameters.hpp"
#include "berth/core/vessel_config.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace berth::identify {
namespace {

std::string num(double v, int digits = 6) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace

VelocitySample decodeOdometryTwistCdr(const std::uint8_t* data, std::size_t size) {
  CdrReader in(data, size, "nav_msgs/msg/Odometry");
  VelocitySample s;
  s.t = in.time("header.stamp");
  in.string("header.frame_id");
  in.string("child_frame_id");
  in.skip(7 * sizeof(double), 8, "pose.pose");
  in.skip(36 * sizeof(double), 8, "pose.covariance");
  s.u = in.read<double>("twist.twist.linear.x");
  s.v = in.read<double>("twist.twist.linear.y");
  in.read<double>("twist.twist.linear.z");
  in.read<double>("twist.twist.angular.x");
  in.read<double>("twist.twist.angular.y");
  s.r = in.read<double>("twist.twist.angular.z");
  if (!std::isfinite(s.t) || !std::isfinite(s.u) || !std::isfinite(s.v) || !std::isfinite(s.r)) {
    in.fail("twist.twist", "a finite stamp and twist");
  }
  return s;
}

CommandSample decodeThrustCommandCdr(const std::uint8_t* data, std::size_t size) {
  CdrReader in(data, size, "berth_msgs/msg/ThrustCommand");
  CommandSample c;
  c.t = in.time("header.stamp");
  in.string("header.frame_id");
  in.read<std::uint64_t>("step");
  for (auto& f : c.thrust) {
    f = in.read<double>("thrust");
    if (!std::isfinite(f)) in.fail("thrust", "finite thrusts");
  }
  return c;
}

namespace {

// The bytes after the last field: a sample ends there (up to 3 bytes of padding aside).
std::size_t bytesLeft(CdrReader& in) {
  std::size_t n = 0;
  try {
    while (n < 8) {
      in.read<std::uint8_t>("end");
      ++n;
    }
  } catch (const CdrDecodeError&) {
  }
  return n;
}

}  // namespace

ThrusterStatusSample decodeThrusterStatusCdr(const std::uint8_t* data, std::size_t size) {
  CdrReader in(data, size, "berth_msgs/msg/ThrusterStatus");
  ThrusterStatusSample s;
  s.t = in.time("header.stamp");
  if (!std::isfinite(s.t)) in.fail("header.stamp", "a finite stamp");
  in.string("header.frame_id");
  for (auto& f : s.commanded) {
    f = in.read<double>("commanded");
    if (!std::isfinite(f)) in.fail("commanded", "finite commands");
  }
  for (auto& f : s.actual) {
    f = in.read<double>("actual");
    if (!std::isfinite(f)) in.fail("actual", "finite thrusts");
  }
  for (auto& c : s.fault) {
    c = in.read<std::uint8_t>("fault");
    if (c > kFaultStuckValue) {
      in.fail("fault", "a FAULT_* code (0 none, 1 stuck zero, 2 stuck value), got " + std::to_string(c));
    }
  }
  for (auto& t : s.fault_time) t = in.read<double>("fault_time");
  const std::size_t left = bytesLeft(in);
  if (left >= 4) {
    in.fail("fault_time", "the end of the sample after " + std::to_string(kThrusterCount) + " thrusters, but " +
                              (left >= 8 ? "8 or more" : std::to_string(left)) +
                              " bytes follow (a drive reporting another number of thrusters?)");
  }
  return s;
}

std::string parameterFileYaml(const IdentifyResult& r, const std::string& node, const std::string& prefix,
                              const std::string& source) {
  std::ostringstream y;
  y << "# The vessel model identified by berth_identify from " << source << "\n"
    << "# (docs/identification.md). Load it after the defaults: --params-file <defaults> --params-file <this>.\n"
    << node << ":\n  ros__parameters:\n";
  std::string ind = "    ";
  if (prefix == "model.") {
    y << ind << "model:\n";
    ind += "  ";
  }
  const auto& v = r.vessel;
  y << ind << "vessel:\n";
  const std::pair<const char*, double> values[] = {{"m11", v.m11},   {"m22", v.m22},   {"m33", v.m33},
                                                   {"d11", v.d11},   {"d22", v.d22},   {"d33", v.d33},
                                                   {"d11q", v.d11q}, {"d22q", v.d22q}, {"d33q", v.d33q}};
  for (const auto& [k, x] : values) y << ind << "  " << k << ": " << num(x) << "\n";
  y << ind << "thrusters:\n";
  for (int i = 0; i < kThrusterCount; ++i) {
    y << ind << "  t" << i << ":\n" << ind << "    time_constant: " << num(r.time_constant) << "\n";
  }
  return y.str();
}

ThrusterLayout thrustersFromSimFile(const std::string& path) {
  params::Parameters p("berth_sim");
  p.loadFile(path);
  return thrusterLayoutFromParameters(p, "");
}

std::string reportText(const IdentifyResult& r, const VesselParams* truth, double true_tau) {
  std::ostringstream o;
  const std::array<double, kParameterCount> t =
      truth ? std::array<double, kParameterCount>{truth->m11, truth->m22, truth->m33, truth->d11, truth->d22,
                                                  truth->d33, truth->d11q, truth->d22q, truth->d33q, true_tau}
            : std::array<double, kParameterCount>{};
  char line[512];
  std::snprintf(line, sizeof line, "%-14s %12s %12s%s\n", "parameter", "value", "std dev", truth ? "        truth  error" : "");
  o << line;
  for (int i = 0; i < kParameterCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    std::snprintf(line, sizeof line, "%-14s %12.5g %12.3g", kParameterNames[k], r.value[k], r.stddev[k]);
    o << line;
    if (!r.fitted[k]) o << " (held)";
    if (truth) {
      std::snprintf(line, sizeof line, " %12.5g %5.1f %%", t[k],
                    t[k] != 0.0 ? 100.0 * (r.value[k] - t[k]) / std::abs(t[k]) : 0.0);
      o << line;
    }
    o << "\n";
  }
  std::snprintf(line, sizeof line,
                "held-out %.1f s (trained on %.1f s, %d windows, %d iterations, %.2f s):\n"
                "  one-step error   u %.4f m/s  v %.4f m/s  r %.4f rad/s (RMS)\n"
                "  %.0f s free run   u %.4f m/s  v %.4f m/s  r %.4f rad/s (RMS)\n"
                "  velocities       u %.4f m/s  v %.4f m/s  r %.4f rad/s (RMS)\n",
                r.holdout_s, r.train_s, r.windows, r.iterations, r.solve_seconds, r.one_step.u, r.one_step.v,
                r.one_step.r, 5.0, r.free_run.u, r.free_run.v, r.free_run.r, r.velocity_rms.u, r.velocity_rms.v,
                r.velocity_rms.r);
  o << line;
  if (r.measured_thrust) {
    o << "thrust input: measured (the drives' delivered thrust); time_constant not identified: held at "
      << num(r.time_constant, 4) << " s, the value the parameter files keep\n";
  }
  for (const auto& w : r.warnings) o << "warning: " << w << "\n";
  return o.str();
}

std::string reportJson(const IdentifyResult& r) {
  JsonObjectWriter params, sd;
  for (int i = 0; i < kParameterCount; ++i) {
    params.number(kParameterNames[static_cast<std::size_t>(i)], r.value[static_cast<std::size_t>(i)], 9);
    sd.number(kParameterNames[static_cast<std::size_t>(i)], r.stddev[static_cast<std::size_t>(i)], 9);
  }
  auto axes = [](const AxisError& e) {
    return JsonObjectWriter().number("u", e.u, 6).number("v", e.v, 6).number("r", e.r, 6).str();
  };
  std::string warnings = "[";
  for (std::size_t i = 0; i < r.warnings.size(); ++i) {
    JsonObjectWriter w;
    w.string("w", r.warnings[i]);
    const std::string s = w.str();  // {"w":"..."}: keep only the string
    warnings += (i ? "," : "") + s.substr(5, s.size() - 6);
  }
  warnings += "]";
  return JsonObjectWriter()
             .raw("parameters", params.str())
             .raw("stddev", sd.str())
             .raw("one_step_rms", axes(r.one_step))
             .raw("free_run_rms", axes(r.free_run))
             .raw("velocity_rms", axes(r.velocity_rms))
             .number("train_s", r.train_s, 3)
             .number("holdout_s", r.holdout_s, 3)
             .integer("windows", r.windows)
             .integer("iterations", r.iterations)
             .number("solve_seconds", r.solve_seconds, 3)
             .string("thrust_input", r.measured_thrust ? "measured" : "commanded")
             .raw("warnings", warnings)
             .str() +
         "\n";
}

}  // namespace berth::identify
