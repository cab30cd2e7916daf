// The identification's input and output as files: the recorded message types it needs (the
// odometry, and the thrust commands or the drives' ThrusterStatus with the measured thrust),
// decoded from the CDR a rosbag2 bag stores (berth/core/cdr_reader.hpp), and the identified
// model written as ROS 2 parameter files for berth_sim (vessel.*, thrusters.t<i>.time_constant)
// and berth_mppi (model.vessel.*, model.thrusters.t<i>.time_constant). DDS-free.
#pragma once

#include "berth/identify/identify.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace berth::identify {

/// nav_msgs/msg/Odometry: the header stamp and the body-frame twist (linear x, y; angular z).
VelocitySample decodeOdometryTwistCdr(const std::uint8_t* data, std::size_t size);
/// berth_msgs/msg/ThrustCommand: the header stamp and the four thrusts.
CommandSample decodeThrustCommandCdr(const std::uint8_t* data, std::size_t size);

/// berth_msgs/msg/ThrusterStatus (idl/berth_msgs/msg/ThrusterStatus.idl): what each drive reports.
struct ThrusterStatusSample {
  double t = 0.0;                              ///< s (the header stamp)
  Thrusts commanded{};                         ///< N, the command each drive executes
  Thrusts actual{};                            ///< N, the thrust each drive delivers
  std::array<std::uint8_t, kThrusterCount> fault{};  ///< FAULT_* (0 none, 1 stuck at zero, 2 stuck at a value)
  std::array<double, kThrusterCount> fault_time{};   ///< s; -1 while no fault
};
inline constexpr std::uint8_t kFaultNone = 0, kFaultStuckZero = 1, kFaultStuckValue = 2;
/// Decodes one sample of exactly kThrusterCount thrusters: a truncated sample, bytes left after
/// fault_time (a drive reporting more thrusters), a fault code outside FAULT_*, or a non-finite
/// stamp, command or thrust throw CdrDecodeError naming the field.
ThrusterStatusSample decodeThrusterStatusCdr(const std::uint8_t* data, std::size_t size);

/// A ROS 2 parameter file for `node` with the identified vessel under `prefix` ("" for
/// berth_sim, "model." for berth_mppi); a header comment says where it came from.
std::string parameterFileYaml(const IdentifyResult& r, const std::string& node, const std::string& prefix,
                              const std::string& source);

/// `thrusters.t<i>.*` of a berth_sim parameter file (defaults: Berth's vessel), for the tools
/// given a user's vessel file (--thrusters-from). Throws params::ParameterError naming the file.
ThrusterLayout thrustersFromSimFile(const std::string& path);

/// The human-readable report: each parameter with its standard deviation (and the truth when
/// given), the held-out errors and the warnings.
std::string reportText(const IdentifyResult& r, const VesselParams* truth = nullptr, double true_tau = -1.0);

/// The same as JSON (identification.json).
std::string reportJson(const IdentifyResult& r);

}  // namespace berth::identify
