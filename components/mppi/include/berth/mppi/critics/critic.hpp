// The one interface of a cost term ("critic", as in Nav2's MPPI). A critic reads its own
// parameters once (`initialize`, keys `<prefix>.<name>`, e.g. `critics.dock_goal.weight`) and then
// only adds its cost for a packet of samples at one rollout step (`score`). It never touches the
// optimizer; everything it may read is in CriticData. Critics are immutable after initialize(),
// so one instance serves every rollout thread.
//
// Packets instead of one K-long array: the optimizer walks kLanes samples through all T steps at
// once so that states stay in registers; a score() call sees those kLanes samples at one step.
#pragma once

#include "berth/core/parameters.hpp"
#include "berth/mppi/models/controller_config.hpp"
#include "berth/mppi/models/dock.hpp"
#include "berth/mppi/models/lanes.hpp"

#include <string>

namespace berth::mppi {

/// State of kLanes samples after step `step` of the rollout, plus derived quantities that several
/// terms share (computed once by the optimizer).
struct CriticData {
  const Lane& x;
  const Lane& y;
  const Lane& psi;
  const Lane& u;
  const Lane& v;
  const Lane& r;
  const Lane& cos_psi;
  const Lane& sin_psi;
  const Lane& xd;         ///< position in the dock frame (x into the berth)
  const Lane& yd;
  const Lane& cos_err;    ///< cos(psi - psi_berthed): psi_dock + berthed_heading_offset
  const Lane& sin_err;    ///< sin(psi - psi_berthed)
  const Lane& dist_goal;  ///< |p - dock centre|
  const Lane& dist_entry; ///< |p - entry|
  const DockContext& dock;
  float half_length, half_beam;  ///< footprint
  int step;        ///< 0 .. horizon-1
  int horizon;
  bool terminal;   ///< step == horizon - 1: terminal costs apply in addition
};

class Critic {
 public:
  virtual ~Critic() = default;
  /// Declares and reads `<prefix>.*`; the profile chooses defaults and, where they differ, the form.
  virtual void initialize(params::Parameters& p, const std::string& prefix, Profile profile) = 0;
  /// Adds this term's cost for the packet to `costs`.
  virtual void score(const CriticData& data, Lane& costs) const = 0;
  virtual const char* name() const = 0;
  bool enabled() const { return enabled_; }

 protected:
  bool enabled_ = true;
};

/// Wrapped angle error of a packet from its cosine and sine.
inline Lane angleFromCosSin(const Lane& c, const Lane& s) { return atan2Lanes(s, c); }

}  // namespace berth::mppi
