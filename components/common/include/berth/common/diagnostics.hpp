// Silent-peer detection and ROS 2 diagnostics (/diagnostics, diagnostic_msgs/DiagnosticArray)
// for the component mains, on top of the DDS layer's EndpointOptions and Subscription counters.
//
// Every component writer offers a finite AUTOMATIC liveliness lease (kLivelinessLease) so a
// reader notices a dead writer process within the lease (alive writers drop to 0) long before
// the participant lease (discovery) expires. Readers request an infinite lease and, unless told
// otherwise, an infinite deadline, so they stay compatible with any writer (ros2 tools, test
// participants). In real-time mode readers may request a finite deadline (wall time) from writers
// that offer at most that; in lockstep no deadline is configured, because sim time may stall.
//
// Diagnostics publishes, every period (1 s wall), one DiagnosticStatus per watched peer topic:
//   STALE  no matched writer, the writers lost liveliness (the peer process is gone), or no
//          sample for stale_after_s (wall) — a silent peer;
//   WARN   a DDS deadline was missed since the last report, or no sample received yet;
//   OK     otherwise;
// plus any status the component sets itself (setStatus), e.g. the simulator's missed deadlines.
#pragma once

#include "berth/common/dds.hpp"

#include <atomic>
#include <cstdint>
#include <chrono>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace berth::dds {

constexpr std::chrono::milliseconds kLivelinessLease{1500};

/// Options of a component's writer: the liveliness lease, and `deadline` (0: infinite).
EndpointOptions writerOptions(std::chrono::nanoseconds deadline = std::chrono::nanoseconds{0});
/// Options of a component's reader: infinite lease, `deadline` (0: infinite).
EndpointOptions readerOptions(std::chrono::nanoseconds deadline = std::chrono::nanoseconds{0});
std::chrono::nanoseconds seconds(double s);

namespace diag_level {
constexpr std::uint8_t kOk = 0, kWarn = 1, kError = 2, kStale = 3;
}
const char* levelName(std::uint8_t level);

/// One watched peer topic. touch() from the subscription callback (cheap, lock-free).
class PeerTopic {
 public:
  PeerTopic(std::string topic, double stale_after_s) : topic_(std::move(topic)), stale_after_s_(stale_after_s) {}
  void touch() {
    last_ns_.store(std::chrono::steady_clock::now().time_since_epoch().count(), std::memory_order_relaxed);
    samples_.fetch_add(1, std::memory_order_relaxed);
  }
  template <class Msg>
  void bind(const Subscription<Msg>& s) {
    const Subscription<Msg>* p = &s;
    std::lock_guard<std::mutex> l(m_);
    matched_ = [p] { return p->matched(); };
    alive_ = [p] { return p->aliveWriters(); };
    misses_ = [p] { return p->deadlineMisses(); };
  }
  /// Level, message and values now; updates the deadline-miss baseline.
  diagnostic_msgs::msg::DiagnosticStatus evaluate(const std::string& node);
  const std::string& topic() const { return topic_; }

 private:
  std::string topic_;
  double stale_after_s_;
  std::atomic<std::int64_t> last_ns_{0};
  std::atomic<std::uint64_t> samples_{0};
  std::mutex m_;
  std::function<int()> matched_, alive_;
  std::function<std::uint64_t()> misses_;
  std::uint64_t misses_reported_ = 0;
  int max_alive_ = 0;
};

class Diagnostics {
 public:
  /// Creates the /diagnostics writer; call start() once every peer is added and bound.
  Diagnostics(Participant& p, std::chrono::milliseconds period = std::chrono::milliseconds(1000));
  ~Diagnostics();
  Diagnostics(const Diagnostics&) = delete;
  Diagnostics& operator=(const Diagnostics&) = delete;

  PeerTopic* addPeer(const std::string& topic, double stale_after_s);
  /// A status of the component's own (name "<node>: <name>"), replaced on each call.
  void setStatus(const std::string& name, std::uint8_t level, const std::string& message,
                 const std::vector<std::pair<std::string, std::string>>& values);
  void start();
  void stop();
  /// The array that the next report would publish (also logs level changes).
  diagnostic_msgs::msg::DiagnosticArray collect();

 private:
  void loop();
  Participant& part_;
  std::chrono::milliseconds period_;
  std::unique_ptr<Publisher<diagnostic_msgs::msg::DiagnosticArray>> pub_;
  std::deque<PeerTopic> peers_;
  std::mutex m_;
  std::vector<diagnostic_msgs::msg::DiagnosticStatus> own_;
  std::vector<std::uint8_t> last_levels_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace berth::dds
