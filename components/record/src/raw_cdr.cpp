#include "berth/record/raw_cdr.hpp"

#include <cstring>
#include <stdexcept>

namespace berth::record {

using eprosima::fastrtps::rtps::SerializedPayload_t;

RawCdrType::RawCdrType(const std::string& dds_type_name) {
  setName(dds_type_name.c_str());
  // Initial payload size only: Berth's endpoints reallocate for larger samples.
  m_typeSize = 64 * 1024;
  m_isGetKeyDefined = false;
  auto_fill_type_object(false);
  auto_fill_type_information(false);
}

bool RawCdrType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& s = static_cast<RawCdrSample*>(data)->cdr;
  if (s.size() < 4 || s.size() > payload->max_size) return false;
  std::memcpy(payload->data, s.data(), s.size());
  payload->length = static_cast<std::uint32_t>(s.size());
  // Second byte of the encapsulation id: 1 little endian, 0 big endian (CDR_LE / CDR_BE).
  payload->encapsulation = s[1] & 1 ? CDR_LE : CDR_BE;
  return true;
}

bool RawCdrType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& s = static_cast<RawCdrSample*>(data)->cdr;
  s.assign(payload->data, payload->data + payload->length);
  return payload->length >= 4;
}

std::function<std::uint32_t()> RawCdrType::getSerializedSizeProvider(void* data) {
  const auto n = static_cast<std::uint32_t>(static_cast<RawCdrSample*>(data)->cdr.size());
  return [n] { return n; };
}

void* RawCdrType::createData() { return new RawCdrSample(); }
void RawCdrType::deleteData(void* data) { delete static_cast<RawCdrSample*>(data); }
bool RawCdrType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) { return false; }

std::string ddsTypeName(const std::string& ros_type) {
  const auto a = ros_type.find('/');
  const auto b = ros_type.rfind('/');
  if (a == std::string::npos || a == b || ros_type.substr(a, b - a + 1) != "/msg/" || b + 1 >= ros_type.size()) {
    throw std::invalid_argument("type '" + ros_type + "': expected pkg/msg/Name");
  }
  return ros_type.substr(0, a) + "::msg::dds_::" + ros_type.substr(b + 1) + "_";
}

std::string rosTypeName(const std::string& dds_type) {
  const std::string mid = "::msg::dds_::";
  const auto a = dds_type.find(mid);
  if (a == std::string::npos || a == 0 || dds_type.size() < a + mid.size() + 2 || dds_type.back() != '_') {
    throw std::invalid_argument("type '" + dds_type + "': expected pkg::msg::dds_::Name_");
  }
  return dds_type.substr(0, a) + "/msg/" + dds_type.substr(a + mid.size(), dds_type.size() - a - mid.size() - 1);
}

}  // namespace berth::record
