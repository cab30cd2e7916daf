// The berth survey's topics and the messages of the perception's answers (berth_topics.hpp).
#include "berth_topics.hpp"

#include "berth/common/conversions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace berth::perception_node {

namespace bd = berth::dds;
namespace bp = berth::perception;

BerthTopics::BerthTopics(dds::Participant& part) {
  pub_ = part.publisher<berth_msgs::msg::BerthDetectionArray>("/dock/detections", bd::QosProfile::kDefault,
                                                              bd::writerOptions());
  markers_ = part.publisher<visualization_msgs::msg::MarkerArray>("/dock/berth_markers", bd::QosProfile::kDefault,
                                                                  bd::writerOptions());
  target_sub_ = part.subscribe<std_msgs::msg::String>(
      "/dock/target", bd::QosProfile::kDefault, [this](const std_msgs::msg::String& s, const auto&) {
        if (auto problem = bp::targetRuleProblem(s.data())) {
          bad_rule_.warn("ignored /dock/target: " + *problem);
          return;
        }
        std::lock_guard<std::mutex> l(m_);
        rule_ = s.data();
      });
}

BerthTopics::~BerthTopics() { target_sub_.reset(); }  // its callback uses the members

std::optional<std::string> BerthTopics::takeRule() {
  std::lock_guard<std::mutex> l(m_);
  auto r = std::move(rule_);
  rule_.reset();
  return r;
}

namespace {

visualization_msgs::msg::Marker marker(const builtin_interfaces::msg::Time& stamp, const std::string& ns, int id,
                                       int type) {
  namespace M = visualization_msgs::msg::Marker_Constants;
  visualization_msgs::msg::Marker m;
  m.header().stamp(stamp);
  m.header().frame_id("map");
  m.ns(ns);
  m.id(id);
  m.type(type);
  m.action(M::ADD);
  m.pose().orientation().w(1.0);
  m.lifetime().sec(2);
  return m;
}

}  // namespace

void BerthTopics::publish(const builtin_interfaces::msg::Time& stamp, const bp::BerthPerception& bpn) {
  namespace M = visualization_msgs::msg::Marker_Constants;
  namespace B = berth_msgs::msg::BerthDetection_Constants;
  const bp::BerthMap& map = bpn.map();
  if (bpn.chooser().changed() || bpn.chooser().reasonChanged()) {
    berth::logLine(processNodeName(), "INFO", "target " + (bpn.chooser().chosen() ? "B" + std::to_string(bpn.chooser().chosen()) : std::string("none")) + ": " + bpn.chooser().reason());
  }
  berth_msgs::msg::BerthDetectionArray arr;
  arr.header().stamp(stamp);
  arr.header().frame_id("map");
  arr.target_id(static_cast<uint32_t>(bpn.chooser().chosen()));
  arr.target_rule(bpn.chooser().rule());
  arr.target_reason(bpn.chooser().reason());
  visualization_msgs::msg::MarkerArray marks;
  const double stamp_s = bd::fromTimeMsg(stamp);
  for (const bp::TrackedBerth& b : map.berths()) {
    if (!b.confirmed(map.config())) continue;
    if (b.seen && b.observations == map.config().confirm_after) {  // confirmed in this scan: once per berth
      berth::logLine(processNodeName(), "INFO",
                     b.name() + " confirmed: " +
                         (b.alongside ? "alongside, a gap of " + formatFixed(b.length, 2)
                                      : "slip " + formatFixed(b.clear_width, 2) + " x " + formatFixed(b.length, 2)) +
                         " m at (" + formatFixed(b.pose.x, 2) + ", " +
                         formatFixed(b.pose.y, 2) + "), heading " + formatFixed(radToDeg(b.pose.psi), 1) + " deg, " +
                         (b.occupied ? "occupied" : "free"));
    }
    const bp::SlipObservation& last = b.history.back();
    berth_msgs::msg::BerthDetection d;
    d.id(static_cast<uint32_t>(b.id));
    d.type(b.alongside ? B::TYPE_ALONGSIDE : B::TYPE_SLIP);
    d.center(bd::toPoint(b.pose.position()));
    d.orientation(b.pose.psi);
    d.entry(bd::toPoint(last.entry(map.config().survey.approach_distance) - last.pose.position() + b.pose.position()));
    d.clear_width(b.clear_width);
    d.length(b.length);
    d.occupied(b.occupied);
    d.size_measured(b.size_measured);
    d.fits(b.fits(bpn.vessel(), map.config()));
    d.seen(b.seen);
    d.observations(static_cast<uint32_t>(b.observations));
    d.age(stamp_s - b.last_seen);
    arr.berths().push_back(d);

    const bool chosen = b.id == bpn.chooser().chosen();
    auto outline = marker(stamp, "berths", b.id, M::LINE_STRIP);
    outline.scale().x(chosen ? 0.12 : 0.05);
    outline.color(chosen ? bd::color(1.0f, 0.85f, 0.0f) : b.occupied ? bd::color(0.9f, 0.15f, 0.1f)
                                                                      : bd::color(0.1f, 0.8f, 0.2f));
    const Pose2 rel = last.pose.inverse();
    for (const Vec2& p : {last.faces[0].a, last.faces[0].b, last.faces[1].b, last.faces[1].a})
      outline.points().push_back(bd::toPoint(b.pose.toParent(rel.toParent(p))));  // last walls, tracked pose
    marks.markers().push_back(outline);
    auto label = marker(stamp, "berth_labels", b.id, M::TEXT_VIEW_FACING);
    label.pose().position(bd::toPoint(b.pose.position(), 1.0));
    label.scale().z(0.4);
    label.color(bd::color(1.0f, 1.0f, 1.0f));
    label.text(b.name() + " " + formatFixed(b.clear_width, 2) + " x " + formatFixed(b.length, 2) + " m" +
               (b.occupied ? " occupied" : " free") + (chosen ? " (target)" : ""));
    marks.markers().push_back(label);
  }
  pub_->publish(arr);
  if (!marks.markers().empty() || last_marker_count_ > 0) markers_->publish(marks);
  last_marker_count_ = marks.markers().size();
}

namespace {
/// Wall lines of no role (berth_msgs WallSegment ROLE_UNKNOWN), appended to msg.walls.
void addUnknownWalls(berth_msgs::msg::DockDetection& msg, const std::vector<berth::Segment>& segs) {
  for (const auto& seg : segs) {
    berth_msgs::msg::WallSegment ws;
    ws.start(bd::toPoint(seg.a));
    ws.end(bd::toPoint(seg.b));
    ws.role(berth_msgs::msg::WallSegment_Constants::ROLE_UNKNOWN);
    ws.clearance(std::numeric_limits<double>::infinity());
    msg.walls().push_back(ws);
  }
}
}  // namespace

void fillDetection(berth_msgs::msg::DockDetection& msg, const bp::DockEstimate& e) {
  msg.detected(e.detected);
  msg.measured(e.measured);
  msg.center(bd::toPoint(e.dock.position()));
  // Alongside: the estimate's pose is the axis towards the quay; a berthed vessel lies along it.
  msg.orientation(e.alongside ? berth::wrapAngle(e.dock.psi + 0.5 * std::numbers::pi) : e.dock.psi);
  msg.berth_type(e.alongside ? berth_msgs::msg::DockDetection_Constants::BERTH_ALONGSIDE
                             : berth_msgs::msg::DockDetection_Constants::BERTH_SLIP);
  msg.entry(bd::toPoint(e.entry));
  msg.quality(e.quality);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) msg.pose_covariance()[3 * i + j] = e.covariance(i, j);
  }
  msg.num_points(static_cast<uint32_t>(std::max(0, e.num_points)));
  msg.visible_walls(static_cast<uint32_t>(std::max(0, e.visible_walls)));
  msg.age(e.age);
  msg.processing_time_ms(static_cast<float>(e.processing_time_ms));
  msg.min_clearance(e.detected ? e.min_clearance : std::numeric_limits<double>::infinity());
  namespace W = berth_msgs::msg::WallSegment_Constants;
  if (!e.detected) {
    // No dock recognised: report the wall lines seen (role unknown) so the controller can
    // look around them.
    addUnknownWalls(msg, e.observed_walls);
    return;
  }
  for (const auto& w : e.walls) {
    berth_msgs::msg::WallSegment ws;
    ws.start(bd::toPoint(w.segment.a));
    ws.end(bd::toPoint(w.segment.b));
    ws.role(w.role == bp::WallRole::Left ? W::ROLE_LEFT : w.role == bp::WallRole::Right ? W::ROLE_RIGHT : W::ROLE_BACK);
    ws.clearance(w.clearance);
    ws.num_points(static_cast<uint32_t>(std::max(0, w.num_points)));
    msg.walls().push_back(ws);
  }
  addUnknownWalls(msg, e.obstacles);  // other walls near the vessel, after the dock's three
}


visualization_msgs::msg::MarkerArray dockMarkers(const berth_msgs::msg::DockDetection& msg, const bp::DockEstimate& e) {
  namespace M = visualization_msgs::msg::Marker_Constants;
  visualization_msgs::msg::MarkerArray arr;
  auto base = [&](const std::string& ns, int type) {
    visualization_msgs::msg::Marker m;
    m.header(msg.header());
    m.ns(ns);
    m.id(0);
    m.type(type);
    m.action(e.detected ? M::ADD : M::DELETE);
    m.pose().orientation().w(1.0);
    m.lifetime().sec(2);
    return m;
  };
  auto walls = base("walls", M::LINE_LIST);
  walls.scale().x(0.08);
  walls.color(e.measured ? bd::color(1.0f, 0.55f, 0.0f) : bd::color(0.6f, 0.6f, 0.6f));
  for (const auto& w : msg.walls()) {
    walls.points().push_back(w.start());
    walls.points().push_back(w.end());
  }
  arr.markers().push_back(walls);
  auto centre = base("center", M::ARROW);
  centre.pose(bd::toPose(e.dock));
  centre.scale().x(1.0);
  centre.scale().y(0.12);
  centre.scale().z(0.12);
  centre.color(bd::color(0.9f, 0.1f, 0.1f));
  arr.markers().push_back(centre);
  auto entry = base("entry", M::SPHERE);
  entry.pose().position(msg.entry());
  entry.scale().x(0.25);
  entry.scale().y(0.25);
  entry.scale().z(0.25);
  entry.color(bd::color(0.1f, 0.7f, 0.1f));
  arr.markers().push_back(entry);
  auto text = base("quality", M::TEXT_VIEW_FACING);
  text.pose().position(msg.center());
  text.pose().position().z(1.0);
  text.scale().z(0.4);
  text.color(bd::color(1.0f, 1.0f, 1.0f));
  text.text("dock q=" + formatFixed(e.quality, 2) + " age=" + formatFixed(e.age, 1) + "s");
  arr.markers().push_back(text);
  return arr;
}

}  // namespace berth::perception_node
