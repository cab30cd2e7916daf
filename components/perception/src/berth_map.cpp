// Berths over time: tracking, the choice, the chosen berth as the dock (berth_map.hpp).
#include "berth/perception/berth_map.hpp"

#include "berth/core/log.hpp"
#include "berth/core/parameters.hpp"

#include <algorithm>
#include <chrono>
#include <numbers>
#include <cmath>
#include <limits>

namespace berth::perception {
namespace {

/// Mean pose, size and occupancy of a berth's history (of its seen-from-inside observations when
/// it has any).
void summarise(TrackedBerth& b) {
  bool any_inner = false;
  int occupied = 0;
  for (const SlipObservation& o : b.history) any_inner = any_inner || o.inner_faces, occupied += o.occupied;
  double x = 0, y = 0, c = 0, s = 0, w = 0, l = 0;
  int n = 0;
  for (const SlipObservation& o : b.history) {
    if (any_inner && !o.inner_faces) continue;
    x += o.pose.x, y += o.pose.y, c += std::cos(o.pose.psi), s += std::sin(o.pose.psi);
    w += o.clear_width, l += o.length, ++n;
  }
  b.pose = {x / n, y / n, std::atan2(s, c)};
  b.clear_width = w / n;
  b.length = l / n;
  b.size_measured = any_inner;
  b.occupied = 2 * occupied > static_cast<int>(b.history.size());
}

bool parseId(const std::string& rule, int& id) {
  if (rule.size() < 2 || rule[0] != 'B') return false;
  id = 0;
  for (std::size_t i = 1; i < rule.size(); ++i) {
    if (rule[i] < '0' || rule[i] > '9' || id > 100000000) return false;
    id = 10 * id + (rule[i] - '0');
  }
  return id > 0;
}

/// The faces within kObstacleRange of the vessel that are not the dock's own walls, nearest first,
/// at most kObstacles (the controller's wall slots beside the dock's three), in the world frame.
std::vector<Segment> obstaclesNear(const std::vector<Face>& faces, const Pose2& vessel, const DockEstimate& dock) {
  constexpr double kObstacleRange = 8.0;
  constexpr std::size_t kObstacles = 5;
  std::vector<std::pair<double, Segment>> near;
  for (const Face& f : faces) {
    const Segment s{vessel.toParent(f.a), vessel.toParent(f.b)};
    bool own = false;
    for (const DockWall& w : dock.walls) own = own || (w.segment.distanceTo(s.a) < 0.3 && w.segment.distanceTo(s.b) < 0.3);
    const double d = s.distanceTo(vessel.position());
    if (!own && d < kObstacleRange) near.push_back({d, s});
  }
  std::sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Segment> out;
  for (std::size_t i = 0; i < near.size() && i < kObstacles; ++i) out.push_back(near[i].second);
  return out;
}

}  // namespace

std::vector<int> BerthMap::update(double stamp, const std::vector<SlipObservation>& slips) {
  for (TrackedBerth& b : berths_) b.seen = false;
  // Nearest pairs first (each berth takes one view per scan): taken in the views' order, a stray
  // view (a phantom or a guess) near a berth could take it from the true view of it in the same
  // scan, which then started a second berth, and the berth chosen was not seen again.
  struct Pair {
    double d;
    std::size_t view, berth;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < slips.size(); ++i) {
    const SlipObservation& o = slips[i];
    for (std::size_t k = 0; k < berths_.size(); ++k) {
      const TrackedBerth& b = berths_[k];
      const double d = (b.pose.position() - o.pose.position()).norm();
      if (b.alongside == o.alongside && d < config_.gate_distance && std::abs(wrapAngle(b.pose.psi - o.pose.psi)) < config_.gate_angle)
        pairs.push_back({d, i, k});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> berth_of(slips.size(), kNone);
  for (const Pair& p : pairs) {
    if (berth_of[p.view] != kNone || berths_[p.berth].seen) continue;
    berth_of[p.view] = p.berth;
    berths_[p.berth].seen = true;
  }
  std::vector<int> ids;
  for (std::size_t i = 0; i < slips.size(); ++i) {
    const SlipObservation& o = slips[i];
    if (berth_of[i] == kNone) {
      berths_.emplace_back();
      berths_.back().id = next_id_++;
      berths_.back().alongside = o.alongside;
      berth_of[i] = berths_.size() - 1;
    }
    TrackedBerth& b = berths_[berth_of[i]];
    b.history.push_back(o);
    while (static_cast<int>(b.history.size()) > config_.window) b.history.pop_front();
    ++b.observations;
    b.last_seen = stamp;
    b.seen = true;
    summarise(b);
    ids.push_back(b.id);
  }
  return ids;
}

const TrackedBerth* BerthMap::find(int id) const {
  for (const TrackedBerth& b : berths_) {
    if (b.id == id) return &b;
  }
  return nullptr;
}

std::optional<std::string> targetRuleProblem(const std::string& rule) {
  int id = 0;
  if (rule == "nearest_free" || rule == "nearest_alongside" || parseId(rule, id)) return std::nullopt;
  return "expected nearest_free, nearest_alongside or a berth id B<n> (n >= 1), got '" + rule + "'";
}

void BerthChooser::setRule(const std::string& rule) {
  rule_ = rule;
  chosen_ = 0;
  refused_ = false;
  reason_ = "target set to " + rule;
}

int BerthChooser::update(const BerthMap& map, const Pose2& vessel) {
  const BerthMapConfig& c = map.config();
  // nearest_free: the nearest slip; nearest_alongside: the nearest alongside berth; B<n>: that
  // one of either kind, else as nearest_free.
  int wanted = 0;
  const bool by_id = parseId(rule_, wanted);
  const bool kind_alongside = rule_ == "nearest_alongside";
  const auto usable = [&](const TrackedBerth& b) { return b.confirmed(c) && !b.occupied && b.fits(vessel_, c); };
  const auto why_not = [&](const TrackedBerth& b) {
    return b.occupied ? b.name() + " is occupied" : b.name() + " is too small (" + formatFixed(b.clear_width, 2) +
                                                        " x " + formatFixed(b.length, 2) + " m)";
  };
  const int before = chosen_;
  const std::string reason_before = reason_;
  std::string left;
  // A berth the vessel is already in, or at the entry of, is kept: it cannot judge it empty then.
  const auto entered = [&](const TrackedBerth& b) {
    const Vec2 l = b.pose.toLocal(vessel.position());
    return l.x() > -0.5 * b.length - c.survey.approach_distance && l.x() < 0.5 * b.length && std::abs(l.y()) < 0.5 * b.clear_width;
  };
  const TrackedBerth* cur = map.find(chosen_);
  const bool inside = cur && entered(*cur);
  if (cur && !usable(*cur) && cur->confirmed(c) && !inside) {
    left = why_not(*cur) + ": ";
    chosen_ = 0;
  }
  if (by_id && chosen_ != wanted && !inside) {
    // The berth asked for: as soon as it is known and usable; refused once, with the reason.
    const TrackedBerth* b = map.find(wanted);
    if (b && usable(*b)) {
      chosen_ = wanted;
      reason_ = left + b->name() + " as asked";
    } else if (b && b->confirmed(c) && !refused_) {
      refused_ = true;
      left += why_not(*b) + ": ";
      if (chosen_ != 0) reason_ = left + "keeping B" + std::to_string(chosen_);
    } else if (!b && chosen_ == 0) {
      left += "B" + std::to_string(wanted) + " not seen yet: ";
    }
  }
  if (chosen_ == 0) {
    const TrackedBerth* best = nullptr;
    double best_d = std::numeric_limits<double>::infinity();
    for (const TrackedBerth& b : map.berths()) {
      if (!usable(b) || b.alongside != kind_alongside) continue;
      const double d = (b.history.back().entry(c.survey.approach_distance) - vessel.position()).norm();
      if (d < best_d) best = &b, best_d = d;
    }
    if (best) {
      chosen_ = best->id;
      reason_ = left + best->name() + (best->alongside ? ", the nearest free alongside berth that fits"
                                                        : ", the nearest free berth that fits");
    }
  }
  reason_changed_ = reason_ != reason_before;
  changed_ = chosen_ != before;
  return chosen_;
}

BerthPerception::BerthPerception(DetectorConfig detector, BerthMapConfig map)
    : detector_(std::move(detector)),
      map_(map),
      chooser_(map.target, detector_.footprint),
      tracker_(trackerFor(false)) {}

DockTracker BerthPerception::trackerFor(bool alongside) const {
  TrackerConfig t = detector_.tracker;
  t.track_size = true;
  // The tracker draws the walls and the entry at the measured size in its template's proportions:
  // the back wall's offset in proportion to the length, the entry as far outside the open face
  // (approach_distance). Alongside, the template is the shallow U of SlipObservation::tpl.
  const SurveyConfig& sc = map_.config().survey;
  DockTemplate base = detector_.dock;
  if (alongside) {
    SlipObservation a;
    a.alongside = true;
    a.standoff = sc.alongside_standoff;
    a.length = 2.0 * base.half_width;
    base = a.tpl(sc.template_thickness, sc.approach_distance);
  } else {
    base.entry_distance = 0.5 * base.side_length + sc.approach_distance;
  }
  return DockTracker(t, base, detector_.footprint);
}

DockMeasurement BerthPerception::measurementOf(const SlipObservation& o, const Pose2& vessel,
                                              const NavigationUncertainty& nav) const {
  const SurveyConfig& sc = map_.config().survey;
  DockMeasurement dm;
  dm.detected = true;
  dm.dock = o.dockPose();
  dm.tpl = o.tpl(sc.template_thickness, sc.approach_distance);
  dm.entry = dm.tpl.entryPoint(dm.dock);
  dm.walls = dockWalls(dm.tpl, dm.dock, vessel, detector_.footprint, &dm.min_clearance);
  for (DockWall& w : dm.walls) w.visible = true;
  dm.visible_walls = 3;
  dm.num_points = o.wall_points;
  dm.size_measured = true;  // the survey tells the back from the open face: the track may start
  dm.quality = o.inner_faces ? 1.0 : 0.6;
  const double sxy = std::max(0.01, 2.0 * o.rms / std::sqrt(std::max(1.0, o.wall_points / 3.0)));
  dm.covariance = Eigen::Vector3d(sxy * sxy, sxy * sxy, 0.003 * 0.003).asDiagonal();
  addNavigationCovariance(dm, vessel, nav);
  return dm;
}

std::optional<DockMeasurement> BerthPerception::quayMeasurement(const TrackedBerth& b, const Pose2& vessel,
                                                                const NavigationUncertainty& nav) const {
  const SurveyConfig& sc = map_.config().survey;
  const Pose2 local = vessel.inverse().compose(tracker_.dock());  // the tracked dock, vessel frame
  const Vec2 a(std::cos(local.psi), std::sin(local.psi));         // its axis, towards the quay
  const Vec2 quay = local.position() + sc.alongside_standoff * a;
  const auto q = findQuay(points_, quay, a, tracker_.size().half_width, sc);
  if (!q) return std::nullopt;
  // In the track's frame (along the quay, out from it, angle): the measured line moves the track
  // out or in along its own axis and turns it; without the gap's ends its place along the quay
  // stays the track's (10 m standard deviation along), so a line measured slightly turned does
  // not slide it along.
  const Vec2 n = q->toward_water, u(-n.y(), n.x());
  const double out = n.dot(quay - q->centroid);  // the tracked quay line this far out of the measured one
  const double lever = u.dot(quay - q->centroid) * Vec2(-u.y(), u.x()).dot(-a);
  Vec2 c = local.position() + out * a;
  double sigma_along = 10.0;
  // The gap's ends, where both show (the boats' ends facing it, between the quay and their
  // sides), looked for square to the measured line (the tracked line's tilt would shift them by
  // tilt x their distance off the quay): their middle places the berth along the quay. Accepted
  // within 1 m of the track's place and 0.5 m of its length.
  const Vec2 on_line = quay + out * a;  // on the measured line (n.a ~ -1)
  if (const auto g = findGapEnds(points_, on_line, -n, 0.3, std::max(0.4, b.clear_width - 0.1), tracker_.size().half_width + 2.0);
      g && std::abs(0.5 * (g->lo + g->hi)) < 1.0 && std::abs(g->hi - g->lo - b.length) < 0.5) {
    c = on_line + 0.5 * (g->lo + g->hi) * Vec2(n.y(), -n.x()) + sc.alongside_standoff * n;
    sigma_along = 0.5 * std::hypot(g->sigma_lo, g->sigma_hi);
  }
  DockMeasurement dm;
  dm.detected = true;
  dm.associated = true;
  dm.dock = vessel.compose(Pose2{c.x(), c.y(), std::atan2(-n.y(), -n.x())});
  dm.tpl = tracker_.size();
  dm.entry = dm.tpl.entryPoint(dm.dock);
  dm.walls = dockWalls(dm.tpl, dm.dock, vessel, detector_.footprint, &dm.min_clearance);
  dm.walls[static_cast<std::size_t>(WallRole::Back)].visible = true;
  dm.visible_walls = 1;
  dm.num_points = q->count;
  dm.quality = 1.0;
  // Variances along the quay, out from it and of the angle, the out-angle covariance (the stand-off
  // swung by the angle over the lever arm), turned into the world's (x, y, theta): along is
  // (-sin h, cos h), out (cos h, sin h), h the track's direction out from the quay.
  const double so = q->sigmaOffset(), sa = q->sigmaAngle();
  const double v_along = sigma_along * sigma_along, v_out = so * so + lever * lever * sa * sa;
  const double c_out_angle = lever * sa * sa;
  const double h = tracker_.dock().psi + std::numbers::pi, ch = std::cos(h), sh = std::sin(h);
  dm.covariance(0, 0) = sh * sh * v_along + ch * ch * v_out;
  dm.covariance(1, 1) = ch * ch * v_along + sh * sh * v_out;
  dm.covariance(0, 1) = dm.covariance(1, 0) = sh * ch * (v_out - v_along);
  dm.covariance(0, 2) = dm.covariance(2, 0) = ch * c_out_angle;
  dm.covariance(1, 2) = dm.covariance(2, 1) = sh * c_out_angle;
  dm.covariance(2, 2) = sa * sa;
  addNavigationCovariance(dm, vessel, nav);
  return dm;
}

BerthSurveyResult BerthPerception::process(double stamp, const ScanView& scan, const Pose2& vessel,
                                           const NavigationUncertainty& nav) {
  const auto t0 = std::chrono::steady_clock::now();
  BerthSurveyResult r;
  std::optional<DockMeasurement> m;
  std::vector<Face> faces;
  if (!scanGeometryProblem(scan) && vessel.finite() && std::isfinite(stamp)) {
    scanToPoints(scan, detector_.mount, detector_.max_range, points_);
    const SurveyConfig& sc = map_.config().survey;
    const Vec2 sensor = detector_.mount.position();
    faces = extractFaces(points_, sensor, scan.angle_increment, sc);
    for (const SlipObservation& o : findSlips(faces, points_, scan, detector_.mount, sc))
      r.slips.push_back(o.transformed(vessel));
    for (const SlipObservation& o : findAlongside(faces, points_, sc)) r.slips.push_back(o.transformed(vessel));
    const std::vector<int> ids = map_.update(stamp, r.slips);
    const int chosen = chooser_.update(map_, vessel);
    if (chooser_.changed()) {
      const TrackedBerth* b = map_.find(chosen);
      tracker_ = trackerFor(b && b->alongside);
    }
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] != chosen || chosen == 0) continue;
      // This scan's view of it; one from outside (its size guessed) gives way to the berth's
      // mean of those seen from inside, when it has any.
      SlipObservation o = r.slips[i];
      if (const TrackedBerth* b = map_.find(chosen); b && !o.inner_faces && b->size_measured) {
        o.pose = b->pose, o.clear_width = b->clear_width, o.length = b->length;
      }
      m = measurementOf(o, vessel, nav);
    }
    // Alongside, not seen whole (inside the gap the boats' outer sides are out of view): the quay.
    const TrackedBerth* b = map_.find(chosen);
    if (!m && b && b->alongside && tracker_.initialised()) m = quayMeasurement(*b, vessel, nav);
  }
  r.target = tracker_.update(stamp, m, vessel);
  const TrackedBerth* target = map_.find(chooser_.chosen());
  r.target.alongside = r.target.detected && target && target->alongside;
  if (!r.target.detected) {  // nothing chosen yet: the walls in view, for the controller's exploring
    for (const Face& f : faces) r.target.observed_walls.push_back({vessel.toParent(f.a), vessel.toParent(f.b)});
  } else {
    r.target.obstacles = obstaclesNear(faces, vessel, r.target);
  }
  r.processing_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.target.processing_time_ms = r.processing_time_ms;
  return r;
}

BerthMapConfig berthMapConfigFromParameters(params::Parameters& p, const DetectorConfig& d) {
  BerthMapConfig c;
  c.enabled = p.declareBool("berths.survey", false,
                            "perceive every slip in view (ids, sizes, occupancy on /dock/detections) and dock into "
                            "the one berths.target names; false: the one-template detector");
  SurveyConfig& s = c.survey;
  s.size = d.size;
  s.template_thickness = d.dock.wall_thickness;
  s.approach_distance = p.declareDouble("berths.approach_distance", s.approach_distance, 0.0, 50.0,
                                        "the entry point lies this far in front of a slip's open face (m)");
  s.wall_thickness = p.declareDouble("berths.wall_thickness", s.wall_thickness, 0.0, 5.0,
                                     "a guess of a wall's thickness, to pass from an outer face to the inner (m)");
  s.occupied_min_points = static_cast<int>(p.declareInt("berths.occupied_min_points", s.occupied_min_points, 1, 100000,
                                                        "returns inside a slip that make it occupied"));
  s.split_threshold = p.declareDouble("berths.split_threshold", s.split_threshold, 0.01, 5.0,
                                      "a run of returns is split where one lies this far off its chord (m)");
  c.confirm_after = static_cast<int>(
      p.declareInt("berths.confirm_after", c.confirm_after, 1, 1000, "observations before a berth is reported"));
  c.window = static_cast<int>(p.declareInt("berths.window", c.window, 1, 10000, "observations a berth's estimate averages"));
  c.target = p.declareString("berths.target", c.target, {},
                             "the berth to dock into: nearest_free (slip), nearest_alongside or B<id>");
  if (auto problem = targetRuleProblem(c.target)) throw params::ParameterError("berths.target: " + *problem);
  c.margin_width = p.declareDouble("berths.margin_width", c.margin_width, 0.0, 10.0,
                                   "clearance a berth must leave on each side of the beam (m)");
  c.margin_length = p.declareDouble("berths.margin_length", c.margin_length, 0.0, 50.0,
                                    "length a berth must have beyond the vessel's (m)");
  return c;
}

}  // namespace berth::perception
