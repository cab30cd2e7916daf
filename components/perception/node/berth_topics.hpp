// The berth survey's topics (issue #14), for berth_perception with berths.survey: every tracked
// berth on /dock/detections (berth_msgs/BerthDetectionArray) and /dock/berth_markers (rviz2:
// outlines green when free, red when occupied, yellow for the chosen one, with labels), and the
// target rule taken at run time from /dock/target (std_msgs/String: nearest_free or B<id>);
// and the markers of the dock the perception answers with, in either mode.
#pragma once

#include "berth/common/dds.hpp"
#include "berth/core/log.hpp"
#include "berth/perception/berth_map.hpp"

#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace berth::perception_node {

/// The perception's answer `e` into `msg` (berth_msgs/DockDetection; its stamp set already): the
/// dock, its walls with their roles and clearances, or without a dock the wall lines seen.
void fillDetection(berth_msgs::msg::DockDetection& msg, const perception::DockEstimate& e);

/// /dock/markers for one answer of the perception (either mode): the dock's walls (orange when
/// measured in this scan, grey when tracked), its centre, its entry point and a label.
visualization_msgs::msg::MarkerArray dockMarkers(const berth_msgs::msg::DockDetection& msg,
                                                 const perception::DockEstimate& e);

class BerthTopics {
 public:
  explicit BerthTopics(dds::Participant& part);
  ~BerthTopics();
  /// The rule last received on /dock/target, once (a bad one is refused with a warning).
  std::optional<std::string> takeRule();
  /// This scan's berths and choice, stamped `stamp`.
  void publish(const builtin_interfaces::msg::Time& stamp, const perception::BerthPerception& berths);

 private:
  std::unique_ptr<dds::Publisher<berth_msgs::msg::BerthDetectionArray>> pub_;
  std::unique_ptr<dds::Publisher<visualization_msgs::msg::MarkerArray>> markers_;
  std::unique_ptr<dds::Subscription<std_msgs::msg::String>> target_sub_;
  std::mutex m_;
  std::optional<std::string> rule_;
  RateLimitedWarning bad_rule_;
  std::size_t last_marker_count_ = 0;
};

}  // namespace berth::perception_node
