// The ROS 2 graph entry of one participant: the `ros_discovery_info` sample (Jazzy
// rmw_dds_common/msg/ParticipantEntitiesInfo) that makes `ros2 node list` / `ros2 node info`
// show a raw Fast DDS participant as a ROS 2 node.
//   - topic `ros_discovery_info` (no rt/ prefix), writer RELIABLE + TRANSIENT_LOCAL + KEEP_LAST 1;
//   - one sample per participant, one node (the participant's node name) in it;
//   - GID = 12-byte GUID prefix + 4-byte entity id (16 bytes, Iron/Jazzy layout);
//   - republished whenever an endpoint of the participant is created or deleted.
// Participant (dds.hpp) owns one GraphAnnouncer and keeps it up to date; nothing else needs it.
#pragma once

#include "berth/common/messages.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/rtps/common/Guid.h>

#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace berth::dds {

/// The DDS topic and type name ROS 2 uses for the graph.
inline constexpr const char* kDiscoveryInfoTopic = "ros_discovery_info";

/// rmw_fastrtps' GID of a GUID: prefix bytes, then entity key and kind.
rmw_dds_common::msg::Gid toGid(const eprosima::fastrtps::rtps::GUID_t& guid);

/// Splits a node name into (namespace, name): "berth_sim" and "/berth_sim" -> ("/", "berth_sim"),
/// "/ns/sub/node" -> ("/ns/sub", "node").
std::pair<std::string, std::string> splitNodeName(const std::string& node_name);

class GraphAnnouncer {
 public:
  /// Creates the `ros_discovery_info` writer under `publisher` and publishes the (empty) node.
  /// Throws DdsError when an entity cannot be created.
  GraphAnnouncer(eprosima::fastdds::dds::DomainParticipant* participant,
                 eprosima::fastdds::dds::Publisher* publisher, const std::string& node_name);
  ~GraphAnnouncer();
  GraphAnnouncer(const GraphAnnouncer&) = delete;
  GraphAnnouncer& operator=(const GraphAnnouncer&) = delete;

  void addWriter(const eprosima::fastrtps::rtps::GUID_t& guid);
  void removeWriter(const eprosima::fastrtps::rtps::GUID_t& guid);
  void addReader(const eprosima::fastrtps::rtps::GUID_t& guid);
  void removeReader(const eprosima::fastrtps::rtps::GUID_t& guid);

  /// The sample as last published.
  rmw_dds_common::msg::ParticipantEntitiesInfo current() const;
  /// Number of samples published so far (one per change).
  std::uint64_t revisions() const;

 private:
  rmw_dds_common::msg::ParticipantEntitiesInfo buildLocked() const;
  void publishLocked();

  mutable std::mutex mutex_;
  eprosima::fastdds::dds::DomainParticipant* participant_;
  eprosima::fastdds::dds::Publisher* publisher_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::string namespace_, name_;
  std::vector<eprosima::fastrtps::rtps::GUID_t> readers_, writers_;
  std::uint64_t revisions_ = 0;
};

}  // namespace berth::dds
