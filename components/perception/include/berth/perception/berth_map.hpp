// Berths over time (issue #14): the survey's slips tracked in the world frame with stable ids,
// the choice of the one to dock into, and that berth as the dock the controller follows.
//
// BerthMap: each scan's slips (world frame) are matched to the tracked berths (nearest within
// gate_distance and gate_angle); an unmatched slip starts a new berth with the next id. A berth's
// pose and size are the mean of its last `window` observations, of those seen from inside when
// there are any (SlipObservation::inner_faces); occupied by majority of the last `window`. A berth
// is confirmed (reported, choosable) after confirm_after observations.
//
// Alongside berths (gaps between moored boats along a quay) are tracked and reported like the
// slips; `nearest_alongside` chooses among them (`nearest_free` among the slips).
//
// BerthChooser: the rule `target` is `nearest_free` (the confirmed free berth that fits the
// vessel, wide by 2 margin_width and long by margin_length, whose entry point is nearest) or
// `B<id>` (that berth as soon as it is known, free and fits; until then, or when it is occupied or
// too small, as nearest_free). A choice is kept until its
// berth turns out occupied or too small: then the next one is taken and the reason kept. Once the
// vessel is at the berth's entry or in it, the choice stays (its own berth cannot be judged free).
//
// BerthPerception: survey -> map -> choice -> the chosen berth's observation of this scan as a
// DockMeasurement for a DockTracker (track_size), which is reset when the choice changes.
#pragma once

#include "berth/perception/berth_survey.hpp"
#include "berth/perception/tracker.hpp"

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace berth::perception {

struct BerthMapConfig {
  bool enabled = false;  ///< berths.survey: the node runs BerthPerception instead of DockPerception
  SurveyConfig survey;
  double gate_distance = 1.0;  ///< m
  double gate_angle = 0.35;    ///< rad
  int confirm_after = 3;
  int window = 20;
  // the choice
  std::string target = "nearest_free";
  double margin_width = 0.3;   ///< m on each side of the beam
  double margin_length = 0.3;  ///< m beyond the vessel's length
};

struct TrackedBerth {
  int id = 0;
  Pose2 pose;
  double clear_width = 0.0, length = 0.0;
  bool occupied = false;
  bool size_measured = false;
  bool seen = false;  ///< observed in the last update
  bool alongside = false;  ///< an alongside berth (SlipObservation::alongside), else a slip
  int observations = 0;
  double last_seen = 0.0;
  std::deque<SlipObservation> history;  ///< the last `window` observations

  bool confirmed(const BerthMapConfig& c) const { return observations >= c.confirm_after; }
  /// A slip: wide and long enough; an alongside berth: a gap of the length and a margin at each end.
  bool fits(const Footprint& vessel, const BerthMapConfig& c) const {
    if (alongside) return length >= vessel.length + 2.0 * c.margin_length;
    return clear_width >= vessel.beam + 2.0 * c.margin_width && length >= vessel.length + c.margin_length;
  }
  std::string name() const { return "B" + std::to_string(id); }
};

class BerthMap {
 public:
  explicit BerthMap(BerthMapConfig config = {}) : config_(std::move(config)) {}
  /// `slips` in the world frame. Returns, per slip, the id of the berth it was matched to.
  std::vector<int> update(double stamp, const std::vector<SlipObservation>& slips);
  const std::vector<TrackedBerth>& berths() const { return berths_; }
  const TrackedBerth* find(int id) const;
  const BerthMapConfig& config() const { return config_; }
  void reset() { berths_.clear(), next_id_ = 1; }

 private:
  BerthMapConfig config_;
  std::vector<TrackedBerth> berths_;
  int next_id_ = 1;
};

/// The rule of a target (`nearest_free` or `B<id>`): nullopt when valid, else what is expected.
std::optional<std::string> targetRuleProblem(const std::string& rule);

class BerthChooser {
 public:
  BerthChooser(std::string rule, Footprint vessel) : rule_(std::move(rule)), vessel_(vessel) {}
  /// The chosen berth's id after this update (0: none yet). `changed` when it differs from before.
  int update(const BerthMap& map, const Pose2& vessel);
  /// A new rule (nearest_free or B<id>), from the start or at run time; the choice is made anew.
  void setRule(const std::string& rule);
  const std::string& rule() const { return rule_; }
  int chosen() const { return chosen_; }
  bool changed() const { return changed_; }
  /// The reason changed in the last update (a new choice, or the berth asked for refused).
  bool reasonChanged() const { return reason_changed_; }
  /// Why the current choice was made (and why the last one was left, if it was).
  const std::string& reason() const { return reason_; }
  void reset() { chosen_ = 0, changed_ = reason_changed_ = refused_ = false, reason_.clear(); }

 private:
  std::string rule_;
  Footprint vessel_;
  int chosen_ = 0;
  bool changed_ = false, reason_changed_ = false;
  bool refused_ = false;  ///< the berth asked for was refused (said once)
  std::string reason_;
};

struct BerthSurveyResult {
  DockEstimate target;                  ///< the chosen berth as the tracked dock
  std::vector<SlipObservation> slips;   ///< this scan's (world frame)
  double processing_time_ms = 0.0;
};

class BerthPerception {
 public:
  BerthPerception(DetectorConfig detector, BerthMapConfig map);
  BerthSurveyResult process(double stamp, const ScanView& scan, const Pose2& vessel, const NavigationUncertainty& nav = {});
  const BerthMap& map() const { return map_; }
  BerthChooser& chooser() { return chooser_; }
  const BerthChooser& chooser() const { return chooser_; }
  const Footprint& vessel() const { return detector_.footprint; }

 private:
  /// A fresh tracker for a slip or an alongside berth.
  DockTracker trackerFor(bool alongside) const;
  /// The chosen berth's observation of this scan as the tracker's measurement.
  DockMeasurement measurementOf(const SlipObservation& o, const Pose2& vessel, const NavigationUncertainty& nav) const;
  /// The tracked alongside berth's quay line alone (findQuay, this scan's points) as a measurement:
  /// its heading and stand-off as the line gives them, its place along the quay the track's (a
  /// large variance along), associated (no gate: the line is the one near the tracked line).
  std::optional<DockMeasurement> quayMeasurement(const TrackedBerth& chosen, const Pose2& vessel,
                                                 const NavigationUncertainty& nav) const;

  DetectorConfig detector_;
  BerthMap map_;
  BerthChooser chooser_;
  DockTracker tracker_;
  ScanPoints points_;
};

/// The berth config read from berths.* (and the survey's size bounds from template.size.*, the
/// template's wall thickness and entry distance from `detector`). Throws params::ParameterError.
BerthMapConfig berthMapConfigFromParameters(params::Parameters& p, const DetectorConfig& detector);

}  // namespace berth::perception
