// The emergency stop as the components obey it: topic /estop, std_msgs/Bool, `data: true`
// engages, `data: false` releases, and the stop holds until released (a component that starts
// or restarts while it is engaged gets the state at once).
//
// Two readers feed one state, so that no writer QoS can make the stop silently ineffective:
//   - latched (reliable, transient local, keep last 1): the QoS the stop is published with
//     (`ros2 topic pub --once /estop std_msgs/msg/Bool "{data: true}" --qos-durability
//     transient_local --qos-reliability reliable`); a late joiner receives the current state;
//   - best effort, volatile: matches every other writer, e.g. a node's default (volatile) or a
//     best-effort publisher, which the latched reader refuses (a reader may not request more
//     durability or reliability than the writer offers).
// A writer matched by both delivers each sample twice; a sample is applied only when its
// sequence number is above the last one applied from the same writer (not the source time
// stamp: a writer's clock may jump). Between writers the
// sample received last wins. Every component that moves the vessel subscribes: berth_mppi
// answers with zero thrust, berth_sim (as a relay would) applies zero thrust whatever
// /cmd_thrust says.
#pragma once

#include "berth/common/dds.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>

namespace berth::dds {

inline constexpr const char* kEstopTopic = "/estop";

class EstopSubscription {
 public:
  /// `on_change(engaged)` runs on a DDS listener thread once per change of state (a repeated
  /// `true` is no change), after engaged() has changed, under the subscription's lock (keep it
  /// short: logging, an atomic).
  explicit EstopSubscription(Participant& p, std::function<void(bool engaged)> on_change = {});
  ~EstopSubscription();
  EstopSubscription(const EstopSubscription&) = delete;
  EstopSubscription& operator=(const EstopSubscription&) = delete;

  /// Whether the last sample applied said `data: true`.
  bool engaged() const { return engaged_.load(std::memory_order_acquire); }
  /// How many times the stop went from released to engaged.
  std::uint64_t engagements() const { return engagements_.load(); }
  /// Samples applied (duplicates of the second reader not counted).
  std::uint64_t samples() const { return samples_.load(); }
  /// Writers matched by either reader (a writer matched by both counts twice).
  int matched() const;

 private:
  class Listener;
  void apply(bool data, const eprosima::fastdds::dds::SampleInfo& info);

  Participant& part_;
  std::function<void(bool)> on_change_;
  std::atomic<bool> engaged_{false};
  std::atomic<std::uint64_t> engagements_{0}, samples_{0};
  std::mutex m_;
  std::map<eprosima::fastrtps::rtps::GUID_t, eprosima::fastrtps::rtps::SequenceNumber_t> last_seq_;  ///< per writer
  std::unique_ptr<Listener> latched_listener_, volatile_listener_;
  eprosima::fastdds::dds::DataReader* latched_ = nullptr;
  eprosima::fastdds::dds::DataReader* volatile_ = nullptr;
};

}  // namespace berth::dds
