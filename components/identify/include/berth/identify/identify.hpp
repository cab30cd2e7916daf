// System identification of Berth's 3-DOF vessel model (berth/core/vessel_model.hpp) from a
// recording: body velocities (u, v, r) from odometry and the commanded thrusts (or the thrusts
// the drives measured: Recording::measured_thrust). The thruster
// geometry is the user's (ThrusterLayout: positions, directions, limits); the fit finds the
// masses and inertia including added mass, linear and quadratic damping per axis, and the
// thrusters' first-order time constant (one for all four).
//
// Method: an equation-error least-squares guess (finite-difference accelerations, linear in the
// nine model parameters), then Ceres output error by multiple shooting: the training part of the
// recording is cut into short windows, each integrated from its own free initial velocity with
// the thrust the lag makes of the commands; robust (Huber) loss, parameters bounded positive. The
// standard deviations come from Ceres' covariance scaled by the residual variance. The last part
// of the recording is held out: one-step and free-run prediction errors are measured on it.
// Plain C++ (Eigen, Ceres in identify.cpp only), no DDS.
#pragma once

#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace berth::identify {

/// The recording is not enough to identify the model (too short, a topic missing, an axis not
/// excited): the message names what is missing.
class InsufficientData : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct VelocitySample {
  double t = 0.0;              ///< s (the odometry stamp)
  double u = 0.0, v = 0.0, r = 0.0;  ///< body-frame surge, sway (m/s), yaw rate (rad/s)
};

struct CommandSample {
  double t = 0.0;   ///< s: from this time on the command holds (zero-order hold)
  Thrusts thrust{};  ///< N, per thruster
};

struct Recording {
  std::vector<VelocitySample> odom;     ///< in time order
  std::vector<CommandSample> commands;  ///< in time order
  /// false: `commands` are the commanded thrusts (saturated to the limits, then through the
  /// thrusters' first-order lag, whose time constant is fitted). true: they are the thrust the
  /// drives measured and delivered (e.g. berth_msgs/msg/ThrusterStatus.actual): the model's input
  /// as they are (held before the first and after the last sample), neither saturated nor lagged;
  /// the time constant is then not identified (held at IdentifyOptions::initial_time_constant).
  bool measured_thrust = false;
  /// With measured thrust, optional (empty, or one per sample of `commands`): the command each
  /// drive executed up to that sample (ThrusterStatus.commanded). With them the thrust between
  /// two samples is the first-order approach towards the later sample's command that passes
  /// through both (exact for a lagged drive, whatever its time constant); without them, or where
  /// the thrust does not move towards the command (a fault, noise), it is linear between them.
  std::vector<Thrusts> drive_commands;
};

/// The fitted quantities, in the order of `kParameterNames`.
inline constexpr int kParameterCount = 10;
inline constexpr std::array<const char*, kParameterCount> kParameterNames = {
    "m11", "m22", "m33", "d11", "d22", "d33", "d11q", "d22q", "d33q", "time_constant"};

struct IdentifyOptions {
  double window_s = 2.0;           ///< multiple-shooting window
  double holdout_fraction = 0.2;   ///< the recording's last part, kept for validation
  double min_duration_s = 30.0;    ///< shorter recordings are refused
  double free_run_s = 5.0;         ///< free-run prediction horizon on the held-out part
  double huber_delta = 3.0;        ///< robust loss, in residual standard deviations
  double min_force_fraction = 0.05;  ///< an axis whose force varies less than this x its range is not excited
  double min_speed = 0.02;         ///< m/s (rad/s for yaw): an axis moving less (RMS) is not excited
  bool fit_time_constant = true;   ///< false (or a measured-thrust recording): keep `initial_time_constant`
  bool fit_quadratic_damping = true;  ///< false: quadratic damping fixed at 0
  double initial_time_constant = 0.1;  ///< s, the fit's start value
  int max_iterations = 100;
};

struct AxisError {
  double u = 0.0, v = 0.0, r = 0.0;  ///< RMS, m/s, m/s, rad/s
};

struct IdentifyResult {
  VesselParams vessel;
  double time_constant = 0.0;                 ///< s (the held value with measured thrust)
  bool measured_thrust = false;               ///< the input was measured thrust (Recording::measured_thrust)
  std::array<double, kParameterCount> value{};   ///< as kParameterNames
  std::array<double, kParameterCount> stddev{};  ///< 1 sigma; NaN where the covariance failed
  std::array<bool, kParameterCount> fitted{};    ///< false: held at its start value
  std::vector<std::string> warnings;          ///< e.g. a parameter the data pins down poorly
  AxisError one_step;                         ///< held-out one-step prediction error
  AxisError free_run;                         ///< held-out free-run error over free_run_s windows
  AxisError velocity_rms;                     ///< the held-out velocities' own RMS (for scale)
  double train_s = 0.0, holdout_s = 0.0;      ///< seconds of data used for each
  int windows = 0, iterations = 0;
  double solve_seconds = 0.0;                 ///< wall time of the whole identification
};

/// Fits the model. Throws InsufficientData when the recording cannot identify it (too short, too
/// few samples, an axis without excitation, a fit that fails: Ceres' solution not usable or not
/// finite, or a fitted model whose held-out prediction is not finite) and std::invalid_argument
/// on unordered input.
IdentifyResult identifyVessel(const Recording& rec, const ThrusterLayout& thrusters, const IdentifyOptions& opt = {},
                              const VesselParams* initial = nullptr);

/// The thrust a first-order lag of time constant `tau` makes of the (saturated) commands, at
/// the times `t` (ascending); before the first command the thrust is 0.
std::vector<Thrusts> laggedThrust(const std::vector<CommandSample>& commands, const ThrusterLayout& thrusters,
                                  double tau, const std::vector<double>& t);

/// Free-run prediction of (u, v, r) from the first sample of `odom[first..last]` with the given
/// model: one value per sample of that range (the first is the measured start).
std::vector<VelocitySample> predictFreeRun(const Recording& rec, const ThrusterLayout& thrusters,
                                           const VesselParams& vessel, double tau, std::size_t first,
                                           std::size_t last);

}  // namespace berth::identify
