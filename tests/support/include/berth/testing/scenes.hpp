// The simulator as a test fixture: LiDAR scans of the simulator's worlds for the perception tests
// and benches. They include this header, never the simulator's own, so the perception library's
// code stays free of the simulator (docs/architecture.md); only this library links berth_simlib.
#pragma once

#include "berth/core/dock.hpp"
#include "berth/core/geometry.hpp"
#include "berth/core/rng.hpp"

#include <memory>
#include <string>
#include <vector>

namespace berth::sim {
struct World;
}

namespace berth::testing {

/// A berth of a world as the world file gives it (the truth the perception tests compare with).
struct BerthTruth {
  std::string id;
  bool slip = true;  ///< false: alongside
  DockSpec dock;     ///< pose, and for a slip its size
  bool occupied = false;
};

/// One of the simulator's worlds: its target berth and every wall (the berths', the structures', the
/// moored boats').
class Scene {
 public:
  /// A world of config/worlds: "paper" (the paper's one slip), "clutter" (a quay wall and a moored
  /// boat added), "marina"; throws params::ParameterError for a name without a file.
  static Scene preset(const std::string& name);
  /// The paper's world with its slip reshaped to `dock` (a slip of another size).
  static Scene slip(const DockSpec& dock);

  /// The berth the simulator's episode would judge (the world file's target).
  const DockSpec& targetDock() const;
  const std::vector<Wall>& walls() const;
  /// Every berth of the world, in file order.
  std::vector<BerthTruth> berths() const;
  const sim::World& world() const { return *world_; }

 private:
  std::shared_ptr<const sim::World> world_;
};

/// The simulator's 2D LiDAR with berth_sim's defaults (3600 rays over 360 deg, 0.1-50 m) and
/// Gaussian range noise of `noise_sigma` (0: exact ranges).
class SceneLidar {
 public:
  explicit SceneLidar(double noise_sigma = 0.1);
  ~SceneLidar();
  SceneLidar(SceneLidar&&) noexcept;

  /// One scan of `scene` from `vessel` into `ranges` (resized to rayCount()), noise from `rng`.
  void scan(const Scene& scene, const Pose2& vessel, Rng& rng, std::vector<float>& ranges) const;

  int rayCount() const;
  double angleMin() const;
  double angleIncrement() const;
  double rangeMin() const;
  double rangeMax() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace berth::testing
