#include "berth/testing/scenes.hpp"

#include "berth/sim/lidar.hpp"
#include "berth/sim/world.hpp"

#include <stdexcept>

namespace berth::testing {

Scene Scene::preset(const std::string& name) {
  Scene s;
  // config/worlds/NAME.yaml (throws params::ParameterError naming the file when there is none)
  s.world_ = std::make_shared<const sim::World>(sim::loadWorldFile(sim::worldFilePath(name)));
  return s;
}

Scene Scene::slip(const DockSpec& dock) {
  Scene s;
  sim::World w;
  w.addDock(dock);
  s.world_ = std::make_shared<const sim::World>(std::move(w));
  return s;
}

const DockSpec& Scene::targetDock() const { return world_->targetDock(); }
const std::vector<Wall>& Scene::walls() const { return world_->walls; }
std::vector<BerthTruth> Scene::berths() const {
  std::vector<BerthTruth> out;
  for (const sim::Berth& b : world_->berths) out.push_back({b.id, b.type == sim::BerthType::kSlip, b.dock, b.occupied});
  return out;
}

struct SceneLidar::Impl {
  sim::LidarSpec spec;
  sim::LidarSimulator lidar;
  explicit Impl(const sim::LidarSpec& s) : spec(s), lidar(s) {}
};

namespace {
sim::LidarSpec specWithNoise(double sigma) {
  sim::LidarSpec s;
  s.noise_sigma = sigma;
  return s;
}
}  // namespace

SceneLidar::SceneLidar(double noise_sigma) : impl_(std::make_unique<Impl>(specWithNoise(noise_sigma))) {}
SceneLidar::~SceneLidar() = default;
SceneLidar::SceneLidar(SceneLidar&&) noexcept = default;

void SceneLidar::scan(const Scene& scene, const Pose2& vessel, Rng& rng, std::vector<float>& ranges) const {
  impl_->lidar.scan(scene.world(), vessel, rng, ranges);
}

int SceneLidar::rayCount() const { return impl_->spec.num_rays; }
double SceneLidar::angleMin() const { return impl_->spec.angle_min; }
double SceneLidar::angleIncrement() const { return impl_->spec.angle_increment; }
double SceneLidar::rangeMin() const { return impl_->spec.range_min; }
double SceneLidar::rangeMax() const { return impl_->spec.range_max; }

}  // namespace berth::testing
