// berth_foxglove: the Foxglove WebSocket bridge. Subscribes to every Berth topic (record/topics.hpp)
// as raw CDR, advertises each as a channel (encoding cdr, schema ros2msg with its dependencies, as
// foxglove_bridge and rosbag2 write them) and forwards the samples untouched to the subscribed
// clients. The DDS listener threads only hand samples to the server (non-blocking, bounded);
// /diagnostics carries the clients, frames sent and dropped. Stops on SIGINT/SIGTERM.
#include "berth/core/component.hpp"
#include "berth/common/diagnostics.hpp"
#include "berth/foxglove/server.hpp"
#include "berth/record/msg_definitions.hpp"
#include "berth/record/raw_cdr.hpp"
#include "berth/record/topics.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>

namespace bd = berth::dds;
namespace bf = berth::foxglove;
namespace br = berth::record;
namespace fdds = eprosima::fastdds::dds;

namespace {

constexpr const char* kNode = "berth_foxglove";

// DDS hop (writer's source timestamp -> reception here), the last kKeep samples of all topics.
class HopLatency {
 public:
  void add(std::int64_t ns) {
    std::lock_guard<std::mutex> l(m_);
    if (ring_.size() < kKeep) ring_.push_back(ns);
    else ring_[next_++ % kKeep] = ns;
  }
  /// (median, p99) in ms; (-1, -1) without samples.
  std::pair<double, double> quantilesMs() {
    std::vector<std::int64_t> v;
    {
      std::lock_guard<std::mutex> l(m_);
      v = ring_;
    }
    if (v.empty()) return {-1.0, -1.0};
    std::sort(v.begin(), v.end());
    auto q = [&](double f) { return 1e-6 * static_cast<double>(v[static_cast<std::size_t>(f * (v.size() - 1))]); };
    return {q(0.5), q(0.99)};
  }

 private:
  static constexpr std::size_t kKeep = 4096;
  std::mutex m_;
  std::vector<std::int64_t> ring_;
  std::size_t next_ = 0;
};

class TopicForwarder : public fdds::DataReaderListener {
 public:
  TopicForwarder(bf::Server& server, std::uint32_t channel, std::string topic, HopLatency& hop)
      : server_(server), channel_(channel), topic_(std::move(topic)), hop_(hop) {}
  void on_data_available(fdds::DataReader* reader) override {
    br::RawCdrSample s;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count();
      hop_.add(now - info.source_timestamp.to_ns());
      server_.publish(channel_, static_cast<std::uint64_t>(now),
                      std::make_shared<const std::vector<std::uint8_t>>(std::move(s.cdr)));
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& st) override {
    if (st.current_count_change > 0) {
      bd::logLine(kNode, "INFO", "forwarding " + topic_ + ": publisher matched (" + std::to_string(st.current_count) +
                                     " now)");
    }
  }
  void on_requested_incompatible_qos(fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus&) override {
    bd::logLine(kNode, "WARN", "a publisher of " + topic_ + " offers incompatible QoS; not forwarded");
  }

 private:
  bf::Server& server_;
  std::uint32_t channel_;
  std::string topic_;
  HopLatency& hop_;
};

// Parameters, then --address / --port (flags win); bad values are usage errors naming the flag.
bf::ServerOptions serverOptions(berth::ComponentContext& ctx) {
  auto& p = ctx.params();
  auto& cl = ctx.commandLine();
  bf::ServerOptions o;
  o.address = p.declareString("server.address", "127.0.0.1", {}, "listen address (IPv4/IPv6 literal); "
                              "not loopback: anyone on the network can watch");
  o.port = static_cast<int>(p.declareInt("server.port", 8765, 0, 65535, "TCP port (0: any free one, logged)"));
  o.max_clients = static_cast<std::size_t>(p.declareInt("server.max_clients", 32, 1, 1024,
                                                        "connections beyond this are refused"));
  o.queue_frames = static_cast<std::size_t>(p.declareInt("server.queue_frames", 64, 1, 100000,
                                                         "per-client send queue; the oldest frame is dropped beyond"));
  o.queue_bytes = 1024u * static_cast<std::size_t>(p.declareInt("server.queue_kib", 16384, 64, 1 << 20,
                                                                "per-client send queue bytes (KiB), drop oldest"));
  o.max_message_bytes = 1024u * static_cast<std::size_t>(p.declareInt("server.max_message_kib", 256, 1, 65536,
                                                                      "a larger client message drops the client"));
  o.idle_timeout_s = static_cast<int>(p.declareInt("server.idle_timeout_s", 10, 1, 3600,
                                                   "a client answering no ping this long (wall s) is dropped"));
  if (const auto a = cl.value("--address")) o.address = *a;
  if (const auto port = cl.number("--port")) {
    if (!(*port >= 0 && *port <= 65535 && *port == static_cast<int>(*port))) {
      throw berth::cli::UsageError("--port: expected an integer in [0, 65535]");
    }
    o.port = static_cast<int>(*port);
  }
  if (bf::classifyAddress(o.address) == bf::AddressKind::kInvalid) {
    throw berth::cli::UsageError("--address '" + o.address + "': expected an IPv4 or IPv6 address, e.g. 127.0.0.1");
  }
  return o;
}

std::vector<bf::Channel> berthChannels(std::vector<std::uint32_t>& latched) {
  std::vector<bf::Channel> channels;
  std::uint32_t id = 1;
  for (const auto& t : br::berthTopics()) {
    channels.push_back({id, t.name, t.ros_type, br::ros2msgDefinition(t.ros_type)});
    if (t.profile == bd::QosProfile::kLatched) latched.push_back(id);
    ++id;
  }
  return channels;
}

void reportStatus(bd::Diagnostics& diag, const bf::ServerStats& s, std::uint64_t& dropped_before,
                  HopLatency& hop) {
  const std::uint64_t dropped = s.frames_dropped + s.samples_dropped;
  const bool dropping = dropped > dropped_before;
  dropped_before = dropped;
  const auto [med, p99] = hop.quantilesMs();
  char lat[64];
  std::snprintf(lat, sizeof lat, "%.3f / %.3f", med, p99);
  diag.setStatus("bridge", dropping ? bd::diag_level::kWarn : bd::diag_level::kOk,
                 dropping ? "dropping frames (a client reads too slowly)" : "ok",
                 {{"clients", std::to_string(s.clients_now)},
                  {"clients_total", std::to_string(s.clients_total)},
                  {"clients_dropped", std::to_string(s.clients_dropped)},
                  {"clients_refused", std::to_string(s.clients_refused)},
                  {"frames_sent", std::to_string(s.frames_sent)},
                  {"frames_dropped", std::to_string(s.frames_dropped)},
                  {"samples_in", std::to_string(s.samples_in)},
                  {"samples_dropped", std::to_string(s.samples_dropped)},
                  {"bad_messages", std::to_string(s.bad_messages)},
                  {"bytes_sent", std::to_string(s.bytes_sent)},
                  {"dds_hop_ms_median_p99", lat}});
}

// The bridge is a viewer: under CPU contention the control loop must win. A higher nice value,
// set before any thread is created (Linux threads inherit it from their creator), makes every
// thread of the bridge (DDS, server) yield to the components. Needs no privilege.
void lowerPriority(int nice_value) {
  if (nice_value == 0) return;
  errno = 0;
  const int before = getpriority(PRIO_PROCESS, 0);
  if (setpriority(PRIO_PROCESS, 0, std::max(before, nice_value)) != 0) {
    bd::logLine(kNode, "WARN", std::string("process.nice: setpriority failed (") + std::strerror(errno) +
                                   "): the bridge competes with the control loop at its own priority");
  }
}

int run(berth::ComponentContext& ctx) {
  const bf::ServerOptions options = serverOptions(ctx);
  const int nice_value = static_cast<int>(ctx.params().declareInt(
      "process.nice", 10, 0, 19, "CPU priority below the components' (nice value; 0: unchanged)"));
  ctx.finishParameters();
  lowerPriority(nice_value);
  if (bf::classifyAddress(options.address) != bf::AddressKind::kLoopback) {
    bd::logLine(kNode, "WARN", "listening on " + options.address + ", not loopback: anyone who reaches this port "
                                   "can watch every topic (the protocol has no authentication)");
  }
  bd::ShutdownSignal::install();
  std::vector<std::uint32_t> latched;
  const auto channels = berthChannels(latched);
  bf::Server server(options, channels, latched);
  bd::Participant part(ctx.domainId(), kNode);
  bd::Diagnostics diag(part);
  HopLatency hop;
  std::vector<std::unique_ptr<TopicForwarder>> listeners;
  std::vector<fdds::DataReader*> readers;
  const auto& topics = br::berthTopics();
  for (std::size_t k = 0; k < topics.size(); ++k) {
    listeners.push_back(std::make_unique<TopicForwarder>(server, channels[k].id, topics[k].name, hop));
    readers.push_back(part.createRawReader(topics[k].name, new br::RawCdrType(br::ddsTypeName(topics[k].ros_type)),
                                           bd::readerQos(topics[k].profile), topics[k].profile,
                                           listeners.back().get()));
  }
  server.start();
  std::uint64_t dropped_before = 0;
  reportStatus(diag, server.stats(), dropped_before, hop);
  diag.start();
  bd::logLine(kNode, "INFO", "ready: ws://" + options.address + ":" + std::to_string(server.port()) + " serving " +
                                 std::to_string(channels.size()) + " channels from domain " +
                                 std::to_string(ctx.domainId()));
  while (!bd::ShutdownSignal::waitFor(std::chrono::milliseconds(500))) {
    reportStatus(diag, server.stats(), dropped_before, hop);
  }
  diag.stop();
  for (auto* r : readers) part.deleteReader(r);
  server.stop();
  const auto s = server.stats();
  const auto [med, p99] = hop.quantilesMs();
  char text[256];
  std::snprintf(text, sizeof text,
                "stopped: %llu clients, %llu frames sent, %llu dropped, %llu clients dropped, %llu bad messages; "
                "DDS hop median %.3f ms, p99 %.3f ms",
                static_cast<unsigned long long>(s.clients_total), static_cast<unsigned long long>(s.frames_sent),
                static_cast<unsigned long long>(s.frames_dropped + s.samples_dropped),
                static_cast<unsigned long long>(s.clients_dropped), static_cast<unsigned long long>(s.bad_messages),
                med, p99);
  bd::logLine(kNode, "INFO", text);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode,
       "Foxglove WebSocket bridge: serves every Berth topic (CDR, ros2msg schemas) to Foxglove on "
       "ws://ADDRESS:PORT (default 127.0.0.1:8765; subprotocol foxglove.websocket.v1 or foxglove.sdk.v1).",
       true},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--address", "ADDR", "listen address (default 127.0.0.1; server.address)");
        cl.addOption("--port", "N", "TCP port (default 8765, 0: any free one; server.port)");
      },
      run);
}
