// rosbag2_storage_mcap's conventions on top of berth/record/mcap.hpp: profile ros2, one schema
// per type (ros2msg, the complete .msg definition), one channel per topic (cdr, metadata
// offered_qos_profiles), log_time = publish_time = the reception time.
#include "berth/record/mcap.hpp"
#include "berth/record/msg_definitions.hpp"
#include "berth/record/storage.hpp"

#include <algorithm>
#include <map>

namespace berth::record {

namespace {

class McapStorageWriter : public StorageWriter {
 public:
  McapStorageWriter(const std::string& path, const BagOptions& options)
      : writer_(path, writerOptions(options)) {}

  void addTopic(const BagTopic& topic) override {
    auto schema = schemas_.find(topic.type);
    if (schema == schemas_.end()) {
      const bool known = msgText(topic.type) != nullptr;
      // A type without a .msg here gets an empty schema (encoding ""), as the spec allows.
      const auto id = writer_.addSchema(topic.type, known ? "ros2msg" : "", known ? ros2msgDefinition(topic.type) : "");
      schema = schemas_.emplace(topic.type, id).first;
    }
    channels_[topic.id] = writer_.addChannel(schema->second, topic.name, topic.serialization_format,
                                             {{"offered_qos_profiles", topic.offered_qos_profiles}});
  }

  void write(std::int64_t topic_id, std::int64_t timestamp_ns, const std::uint8_t* data, std::size_t size) override {
    const auto t = static_cast<std::uint64_t>(std::max<std::int64_t>(0, timestamp_ns));
    writer_.write(channels_.at(topic_id), t, t, data, size);
  }

  void flush() override { writer_.flush(); }
  void close() override { writer_.close(); }

 private:
  static mcap::WriterOptions writerOptions(const BagOptions& options) {
    mcap::WriterOptions w;
    w.compression = options.compression;
    w.chunk_size = options.mcap_chunk_size;
    return w;
  }
  mcap::Writer writer_;
  std::map<std::string, std::uint16_t> schemas_;
  std::map<std::int64_t, std::uint16_t> channels_;
};

class McapStorageReader : public StorageReader {
 public:
  explicit McapStorageReader(const std::vector<std::string>& paths) {
    for (const auto& path : paths) files_.emplace_back(path);
    for (const auto& file : files_) {
      for (const auto& [id, c] : file.channels()) {
        const bool known =
            std::any_of(topics_.begin(), topics_.end(), [&](const BagTopic& k) { return k.name == c.topic; });
        if (known) continue;
        const auto schema = file.schemas().find(c.schema_id);
        const auto qos = c.metadata.find("offered_qos_profiles");
        topics_.push_back({static_cast<std::int64_t>(topics_.size() + 1), c.topic,
                           schema != file.schemas().end() ? schema->second.name : "", c.message_encoding,
                           qos != c.metadata.end() ? qos->second : ""});
      }
    }
  }

  const std::vector<BagTopic>& topics() const override { return topics_; }

  std::vector<BagMessage> messages() const override {
    std::vector<BagMessage> out;
    for (const auto& file : files_) {
      std::map<std::uint16_t, std::int64_t> ids;  // this file's channel ids -> the reader's topic ids
      for (const auto& [id, c] : file.channels()) {
        for (const auto& t : topics_) {
          if (t.name == c.topic) ids[id] = t.id;
        }
      }
      for (const auto& m : file.messages()) {
        const auto id = ids.find(m.channel_id);
        out.push_back({id != ids.end() ? id->second : -1, static_cast<std::int64_t>(m.log_time), m.data});
      }
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const BagMessage& a, const BagMessage& b) { return a.timestamp_ns < b.timestamp_ns; });
    return out;
  }

 private:
  std::vector<mcap::Reader> files_;
  std::vector<BagTopic> topics_;
};

}  // namespace

std::unique_ptr<StorageWriter> makeMcapWriter(const std::string& path, const BagOptions& options) {
  return std::make_unique<McapStorageWriter>(path, options);
}

std::unique_ptr<StorageReader> makeMcapReader(const std::vector<std::string>& paths) {
  return std::make_unique<McapStorageReader>(paths);
}

}  // namespace berth::record
