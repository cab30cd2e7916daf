#include "berth/common/graph.hpp"

#include "berth/common/dds.hpp"

#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <cstring>

namespace berth::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::GUID_t;

rmw_dds_common::msg::Gid toGid(const GUID_t& guid) {
  static_assert(sizeof(guid.guidPrefix.value) == 12 && sizeof(guid.entityId.value) == 4);
  std::array<std::uint8_t, 16> data{};
  std::memcpy(data.data(), guid.guidPrefix.value, 12);
  std::memcpy(data.data() + 12, guid.entityId.value, 4);
  rmw_dds_common::msg::Gid gid;
  gid.data(data);
  return gid;
}

std::pair<std::string, std::string> splitNodeName(const std::string& node_name) {
  std::string n = node_name;
  if (n.empty() || n.front() != '/') n.insert(n.begin(), '/');
  const auto slash = n.rfind('/');
  std::string ns = slash == 0 ? "/" : n.substr(0, slash);
  return {ns, n.substr(slash + 1)};
}

GraphAnnouncer::GraphAnnouncer(fdds::DomainParticipant* participant, fdds::Publisher* publisher,
                               const std::string& node_name)
    : participant_(participant), publisher_(publisher) {
  std::tie(namespace_, name_) = splitNodeName(node_name);
  fdds::TypeSupport ts(new rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType());
  const std::string type_name = ts.get_type_name();
  if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(node_name + ": cannot register type " + type_name);
  }
  topic_ = participant_->create_topic(kDiscoveryInfoTopic, type_name, topicQos(QosProfile::kLatched));
  if (!topic_) throw DdsError(node_name + ": cannot create topic " + std::string(kDiscoveryInfoTopic));
  writer_ = publisher_->create_datawriter(topic_, writerQos(QosProfile::kLatched));
  if (!writer_) {
    participant_->delete_topic(topic_);
    throw DdsError(node_name + ": cannot create the " + std::string(kDiscoveryInfoTopic) + " DataWriter");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  publishLocked();
}

GraphAnnouncer::~GraphAnnouncer() {
  publisher_->delete_datawriter(writer_);
  participant_->delete_topic(topic_);
}

void GraphAnnouncer::addWriter(const GUID_t& guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  writers_.push_back(guid);
  publishLocked();
}
void GraphAnnouncer::removeWriter(const GUID_t& guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  writers_.erase(std::remove(writers_.begin(), writers_.end(), guid), writers_.end());
  publishLocked();
}
void GraphAnnouncer::addReader(const GUID_t& guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  readers_.push_back(guid);
  publishLocked();
}
void GraphAnnouncer::removeReader(const GUID_t& guid) {
  std::lock_guard<std::mutex> lock(mutex_);
  readers_.erase(std::remove(readers_.begin(), readers_.end(), guid), readers_.end());
  publishLocked();
}

rmw_dds_common::msg::ParticipantEntitiesInfo GraphAnnouncer::current() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return buildLocked();
}
std::uint64_t GraphAnnouncer::revisions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return revisions_;
}

rmw_dds_common::msg::ParticipantEntitiesInfo GraphAnnouncer::buildLocked() const {
  rmw_dds_common::msg::NodeEntitiesInfo node;
  node.node_namespace(namespace_);
  node.node_name(name_);
  for (const auto& g : readers_) node.reader_gid_seq().push_back(toGid(g));
  for (const auto& g : writers_) node.writer_gid_seq().push_back(toGid(g));
  rmw_dds_common::msg::ParticipantEntitiesInfo info;
  info.gid(toGid(participant_->guid()));
  info.node_entities_info_seq().push_back(std::move(node));
  return info;
}

void GraphAnnouncer::publishLocked() {
  auto info = buildLocked();
  if (!writer_->write(&info)) {
    logLine(name_, "WARN", std::string("cannot publish the ") + kDiscoveryInfoTopic + " sample");
    return;
  }
  ++revisions_;
}

}  // namespace berth::dds
