#include "berth/perception/tracker.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace berth::perception {

DockTracker::DockTracker(TrackerConfig config, DockTemplate tpl, Footprint footprint)
    : config_(config), base_(tpl), tpl_(tpl), footprint_(footprint) {}

void DockTracker::reset() {
  initialised_ = false;
  rejections_ = 0;
  quality_ = 0.0;
  tpl_ = base_;
  size_count_ = 0;
}

void DockTracker::addSize(const DockMeasurement& m) {
  if (!config_.track_size) return;
  if (!m.size_measured) return;
  // The mean of the measured sizes, over the last ~20 once there are that many.
  size_count_ = std::min(size_count_ + 1, 20);
  const double k = 1.0 / size_count_;
  const double hw = size_count_ == 1 ? m.tpl.half_width : tpl_.half_width + k * (m.tpl.half_width - tpl_.half_width);
  const double len =
      size_count_ == 1 ? m.tpl.side_length : tpl_.side_length + k * (m.tpl.side_length - tpl_.side_length);
  tpl_ = resized(base_, hw, len);
}

void DockTracker::initialise(double stamp, const DockMeasurement& m) {
  initialised_ = true;
  dock_ = m.dock;
  P_ = m.covariance;
  last_measured_stamp_ = stamp;
  quality_ = m.quality;
  rejections_ = 0;
  size_count_ = 0;
  addSize(m);
}

bool DockTracker::rejectRestarts(double stamp, const DockMeasurement& m, bool can_start) {
  // Rejections that agree with each other mean the track, not the measurements, is wrong.
  bool consistent = rejections_ == 0;
  if (!consistent) {
    const Eigen::Vector3d q(m.dock.x - last_rejected_.x, m.dock.y - last_rejected_.y,
                            wrapAngle(m.dock.psi - last_rejected_.psi));
    consistent = q.dot((last_rejected_cov_ + m.covariance).ldlt().solve(q)) <= config_.gate_chi2;
  }
  rejections_ = consistent ? rejections_ + 1 : 1;
  if (rejections_ == 1) first_rejected_stamp_ = stamp;
  last_rejected_ = m.dock;
  last_rejected_cov_ = m.covariance;
  return can_start && rejections_ >= config_.reinit_after_rejections &&
         stamp - first_rejected_stamp_ >= config_.reinit_min_s - 1e-9;
}

DockEstimate DockTracker::update(double stamp, const std::optional<DockMeasurement>& meas, const Pose2& vessel) {
  DockEstimate e;
  if (initialised_) {
    const double dt = std::max(0.0, stamp - last_stamp_);
    P_(0, 0) += config_.process_noise_xy * config_.process_noise_xy * dt;
    P_(1, 1) += config_.process_noise_xy * config_.process_noise_xy * dt;
    P_(2, 2) += config_.process_noise_theta * config_.process_noise_theta * dt;
  }
  last_stamp_ = stamp;
  // A measurement with a non-finite pose or covariance would poison the filter for good.
  const bool usable = meas && meas->detected && meas->quality >= config_.min_quality &&
                      meas->dock.finite() && meas->covariance.allFinite();
  if (usable) {
    const DockMeasurement& m = *meas;
    // With the size unknown, a track starts only from a view that measured it (the whole U and an
    // open end): a corner alone leaves the size and which wall is the back open. Starting from any
    // three-wall view instead docked 90-95 % from the side in 20-run campaigns, with collisions
    // where the back and the open face were swapped (docs/perception.md, "Size search").
    const bool can_start = !config_.track_size || m.size_measured;
    if (!initialised_) {
      if (can_start) {
        initialise(stamp, m);
        e.measured = true;
      }
    } else {
      const Eigen::Vector3d nu(m.dock.x - dock_.x, m.dock.y - dock_.y, wrapAngle(m.dock.psi - dock_.psi));
      const Eigen::Matrix3d S = P_ + m.covariance;
      const double d2 = nu.dot(S.ldlt().solve(nu));
      if (d2 <= config_.gate_chi2 || m.associated) {
        const Eigen::Matrix3d K = P_ * S.inverse();
        const Eigen::Vector3d dx = K * nu;
        dock_ = {dock_.x + dx.x(), dock_.y + dx.y(), wrapAngle(dock_.psi + dx.z())};
        const Eigen::Matrix3d IK = Eigen::Matrix3d::Identity() - K;
        P_ = IK * P_ * IK.transpose() + K * m.covariance * K.transpose();  // Joseph form
        P_ = 0.5 * (P_ + P_.transpose());
        last_measured_stamp_ = stamp;
        quality_ = m.quality;
        rejections_ = 0;
        addSize(m);
        e.measured = true;
      } else if (rejectRestarts(stamp, m, can_start)) {
        initialise(stamp, m);
        e.measured = true;
      } else {
        e.rejected = true;
      }
    }
    if (e.measured) {
      e.num_points = m.num_points;
      e.visible_walls = m.visible_walls;
    }
  }
  e.detected = initialised_;
  if (!initialised_) return e;
  e.dock = dock_;
  e.entry = tpl_.entryPoint(dock_);
  e.walls = dockWalls(tpl_, dock_, vessel, footprint_, &e.min_clearance);
  e.tpl = tpl_;
  if (e.measured) {
    for (int k = 0; k < 3; ++k) {
      e.walls[static_cast<std::size_t>(k)].num_points = meas->walls[static_cast<std::size_t>(k)].num_points;
      e.walls[static_cast<std::size_t>(k)].visible = meas->walls[static_cast<std::size_t>(k)].visible;
    }
  }
  e.quality = quality_;
  e.covariance = P_;
  e.age = stamp - last_measured_stamp_;
  return e;
}

namespace {
TrackerConfig withSizeTracking(const DetectorConfig& c) {
  TrackerConfig t = c.tracker;
  t.track_size = c.estimate_size;
  return t;
}
}  // namespace

DockPerception::DockPerception(DetectorConfig config)
    : detector_(config), tracker_(withSizeTracking(config), config.dock, config.footprint) {}

void addNavigationCovariance(DockMeasurement& m, const Pose2& v, const NavigationUncertainty& nav) {
  if (!(nav.sigma_xy > 0.0) && !(nav.sigma_psi > 0.0)) return;
  const double sxy = std::isfinite(nav.sigma_xy) ? nav.sigma_xy : 0.0;
  const double spsi = std::isfinite(nav.sigma_psi) ? nav.sigma_psi : 0.0;
  const Eigen::Vector3d j(-(m.dock.y - v.y), m.dock.x - v.x, 1.0);
  m.covariance(0, 0) += sxy * sxy;
  m.covariance(1, 1) += sxy * sxy;
  m.covariance += spsi * spsi * j * j.transpose();
}

DockEstimate DockPerception::process(double stamp, const ScanView& scan, const Pose2& vessel_pose_world,
                                     const NavigationUncertainty& nav) {
  const auto t0 = std::chrono::steady_clock::now();
  const Pose2& v = vessel_pose_world;
  if (!std::isfinite(stamp) || !v.finite()) {
    last_ = DockMeasurement{};
    return DockEstimate{};
  }
  last_ = detector_.detect(scan, vessel_pose_world);
  if (last_.detected) addNavigationCovariance(last_, vessel_pose_world, nav);
  DockEstimate e = tracker_.update(stamp, last_, vessel_pose_world);
  e.observed_walls = last_.observed_walls;
  e.processing_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace berth::perception
