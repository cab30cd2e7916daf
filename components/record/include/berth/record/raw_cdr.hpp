// A Fast DDS type that carries a sample's serialized CDR untouched: the reader side keeps the
// payload bytes exactly as they came off the wire (4-byte encapsulation header included), the
// writer side puts them back on the wire as they are. It matches any writer or reader whose type
// has the same DDS type name, so the recorder and the player need no generated code per type.
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace berth::record {

struct RawCdrSample {
  std::vector<std::uint8_t> cdr;  ///< encapsulation header + body
};

class RawCdrType : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// `dds_type_name`: e.g. sensor_msgs::msg::dds_::LaserScan_.
  explicit RawCdrType(const std::string& dds_type_name);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
};

/// `sensor_msgs/msg/LaserScan` -> `sensor_msgs::msg::dds_::LaserScan_` (what rmw does).
/// Throws std::invalid_argument for a name not of the form pkg/msg/Name.
std::string ddsTypeName(const std::string& ros_type);
/// The inverse; throws std::invalid_argument for a name not of the form pkg::msg::dds_::Name_.
std::string rosTypeName(const std::string& dds_type);

}  // namespace berth::record
