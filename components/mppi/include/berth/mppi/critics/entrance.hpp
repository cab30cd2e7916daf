// Dock entrance cost (eq. 24): leads the vessel to the entry point until it has been reached
// (the latch lives in DockContext, set by the controller from the real state, never unset).
// paper: w ||p - p_entry||. berth: w times the path length to the entry around the dock
// (tools/dock_path.hpp), so that from beside or behind the dock the cost leads around it.
#pragma once

#include "berth/mppi/critics/critic.hpp"
#include "berth/mppi/tools/dock_path.hpp"

namespace berth::mppi {

class EntranceCritic : public Critic {
 public:
  void initialize(params::Parameters& p, const std::string& prefix, Profile profile) override {
    paper_ = profile == Profile::kPaper;
    enabled_ = p.declareBool(prefix + ".enabled", true, "use the dock entrance cost");
    weight_ = float(p.declareDouble(prefix + ".weight", paper_ ? 3.0 : 3.0, 0, 1e6, "w_dock_entrance per m"));
    shape_.inflation = float(p.declareDouble(prefix + ".inflation", 1.2, 0, 10, "berth: margin around the dock (m)"));
    shape_.approach_offset =
        float(p.declareDouble(prefix + ".approach_offset", 0.4, 0, 10, "berth: approach point before the inflated dock (m)"));
    shape_.lateral_penalty =
        float(p.declareDouble(prefix + ".lateral_penalty", 2.0, 0, 100, "berth: straight leg, cost per m off the axis"));
  }
  void score(const CriticData& d, Lane& costs) const override {
    if (d.dock.entrance_latched) return;
    if (paper_) {
      costs += weight_ * d.dist_entry;
    } else {
      costs += weight_ * dockPathDistance(d.dock, shape_, d.xd, d.yd);
    }
  }
  const char* name() const override { return "entrance"; }
  const DockPathShape& shape() const { return shape_; }

 private:
  bool paper_ = false;
  float weight_ = 0;
  DockPathShape shape_;
};

}  // namespace berth::mppi
