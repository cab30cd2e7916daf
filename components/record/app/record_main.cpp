// berth_record: records every Berth topic (record/topics.hpp) into a rosbag2 bag (MCAP by default,
// as ROS 2 Jazzy, or sqlite3; metadata.yaml v5) that `ros2 bag info` / `ros2 bag play` and
// berth_play accept. Each sample is stored as the CDR bytes that came off the wire; timestamps are
// reception times (ns since the epoch), as ros2 bag record stores them. Stops on SIGINT/SIGTERM,
// then finishes the storage file (MCAP: last chunk, summary, footer) and writes metadata.yaml.
#include "berth/core/component.hpp"
#include "berth/common/dds.hpp"
#include "berth/record/bag.hpp"
#include "berth/record/raw_cdr.hpp"
#include "berth/record/topics.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace bd = berth::dds;
namespace br = berth::record;
namespace fdds = eprosima::fastdds::dds;

namespace {

constexpr const char* kNode = "berth_record";

br::OfferedQos offeredOf(bd::QosProfile p) {
  const auto q = bd::writerQos(p);
  return {q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS,
          q.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS, q.history().depth};
}

// Takes every sample of one topic and appends it to the bag (the topic is added to the bag on
// its first sample, so the bag lists only topics that carried data, like ros2 bag record).
class TopicRecorder : public fdds::DataReaderListener {
 public:
  TopicRecorder(br::BagWriter& bag, br::BerthTopic topic, std::atomic<std::int64_t>& write_ns)
      : bag_(bag), topic_(std::move(topic)), write_ns_(write_ns) {}
  void on_data_available(fdds::DataReader* reader) override {
    br::RawCdrSample s;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
      try {
        if (id_ < 0) {
          id_ = bag_.addTopic({0, topic_.name, topic_.ros_type, "cdr", br::offeredQosYaml(offeredOf(topic_.profile))});
        }
        const auto t0 = std::chrono::steady_clock::now();
        bag_.write(id_, now, s.cdr.data(), s.cdr.size());
        write_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
      } catch (const std::exception& e) {
        if (!failed_.exchange(true)) bd::logLine(kNode, "ERROR", topic_.name + ": " + e.what());
      }
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& st) override {
    // Says what is being recorded (and lets a script start a run once the recorder is listening).
    if (st.current_count_change > 0) {
      bd::logLine(kNode, "INFO", "recording " + topic_.name + ": publisher matched (" +
                                     std::to_string(st.current_count) + " now)");
    }
  }
  void on_requested_incompatible_qos(fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus&) override {
    bd::logLine(kNode, "WARN", "a publisher of " + topic_.name + " offers incompatible QoS; not recorded");
  }

 private:
  br::BagWriter& bag_;
  br::BerthTopic topic_;
  std::atomic<std::int64_t>& write_ns_;  // time spent in BagWriter::write, all topics
  std::int64_t id_ = -1;
  std::atomic<bool> failed_{false};
};

// --storage, --compression, --chunk-size-kib; a bad value is a usage error naming the flag.
br::BagOptions bagOptions(const berth::cli::CommandLine& cl) {
  br::BagOptions o;
  o.storage = br::Storage::kMcap;
  try {
    if (cl.value("--storage")) o.storage = br::storageFromName(*cl.value("--storage"));
  } catch (const std::invalid_argument& e) {
    throw berth::cli::UsageError(std::string("--storage: ") + e.what());
  }
  try {
    if (cl.value("--compression")) o.compression = br::compressionFromName(*cl.value("--compression"));
  } catch (const std::invalid_argument& e) {
    throw berth::cli::UsageError(std::string("--compression: ") + e.what());
  }
  if (o.compression != br::Compression::kNone && o.storage != br::Storage::kMcap) {
    throw berth::cli::UsageError("--compression zstd: only with --storage mcap (sqlite3 bags are uncompressed)");
  }
  if (const auto kib = cl.number("--chunk-size-kib")) {
    if (!(*kib >= 1 && *kib <= 1024 * 1024)) throw berth::cli::UsageError("--chunk-size-kib: expected 1 .. 1048576");
    o.mcap_chunk_size = static_cast<std::size_t>(*kib * 1024);
  }
  return o;
}

int run(berth::ComponentContext& ctx) {
  auto& cl = ctx.commandLine();
  const auto out = cl.value("--out");
  if (!out || out->empty()) throw berth::cli::UsageError("--out DIR is required (the bag folder to create)");
  const int domain = berth::cli::resolveDomainId(cl);
  const br::BagOptions options = bagOptions(cl);
  bd::ShutdownSignal::install();

  br::BagWriter bag(*out, options);
  bd::Participant part(domain, kNode);
  std::atomic<std::int64_t> write_ns{0};
  std::vector<std::unique_ptr<TopicRecorder>> listeners;
  std::vector<fdds::DataReader*> readers;
  for (const auto& t : br::berthTopics()) {
    auto qos = bd::readerQos(t.profile);
    // A recorder keeps everything it is sent (history is not part of QoS matching).
    if (t.profile != bd::QosProfile::kLatched) qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    listeners.push_back(std::make_unique<TopicRecorder>(bag, t, write_ns));
    readers.push_back(part.createRawReader(t.name, new br::RawCdrType(br::ddsTypeName(t.ros_type)), qos, t.profile,
                                           listeners.back().get()));
  }
  bd::logLine(kNode, "INFO", "ready: recording " + std::to_string(readers.size()) + " topics on domain " +
                                 std::to_string(domain) + " into " + bag.storagePath());
  while (!bd::ShutdownSignal::waitFor(std::chrono::milliseconds(200))) bag.flush();
  for (auto* r : readers) part.deleteReader(r);
  const auto t0 = std::chrono::steady_clock::now();
  bag.close();
  const double close_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(bag.storagePath(), ec);
  char timing[160];
  std::snprintf(timing, sizeof timing, " (%s, %llu bytes; writes %.1f ms in all, close %.1f ms)",
                br::storageName(options.storage), static_cast<unsigned long long>(ec ? 0 : bytes),
                1e-6 * static_cast<double>(write_ns.load()), close_ms);
  bd::logLine(kNode, "INFO", "stopped: " + std::to_string(bag.messageCount()) + " messages in " + *out + timing);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode,
       "Records every Berth topic into a rosbag2 bag (MCAP or sqlite3, metadata.yaml version 5) with the "
       "samples' on-wire CDR. Stops on SIGINT/SIGTERM and finishes the storage file and metadata.yaml.",
       false},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--domain", "N", "DDS domain id (default: ROS_DOMAIN_ID, else 0)");
        cl.addOption("--out", "DIR", "bag folder to create; must not exist");
        cl.addOption("--storage", "mcap|sqlite3", "storage plugin format (default mcap, as ROS 2 Jazzy)");
        cl.addOption("--compression", "none|zstd", "MCAP chunk compression (default none; mcap only)");
        cl.addOption("--chunk-size-kib", "N", "MCAP chunk size, uncompressed KiB (default 768, as rosbag2)");
      },
      run);
}
