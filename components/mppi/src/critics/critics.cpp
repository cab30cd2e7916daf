#include "berth/mppi/critics/clearance.hpp"
#include "berth/mppi/critics/critic_set.hpp"
#include "berth/mppi/critics/dock_goal.hpp"
#include "berth/mppi/critics/dock_heading.hpp"
#include "berth/mppi/critics/dock_orientation.hpp"
#include "berth/mppi/critics/entrance.hpp"
#include "berth/mppi/critics/terminal.hpp"
#include "berth/mppi/critics/velocity.hpp"

namespace berth::mppi {

std::vector<std::shared_ptr<const Critic>> makeCritics(params::Parameters& p, Profile profile) {
  std::vector<std::shared_ptr<Critic>> all = {
      std::make_shared<DockGoalCritic>(),        std::make_shared<VelocityCritic>(),
      std::make_shared<DockHeadingCritic>(),     std::make_shared<DockOrientationCritic>(),
      std::make_shared<ClearanceCritic>(),       std::make_shared<EntranceCritic>(),
      std::make_shared<TerminalCritic>(),
  };
  std::vector<std::shared_ptr<const Critic>> out;
  for (auto& c : all) {
    c->initialize(p, std::string("critics.") + c->name(), profile);
    out.push_back(c);
  }
  return out;
}

}  // namespace berth::mppi
