// libFuzzer target: CDR deserialization of every berth_msgs type (ThrustCommand, DockDetection,
// EpisodeStatus, WallSegment). The input is a serialized payload (4-byte encapsulation header +
// CDR body) as Fast DDS hands it to the type support. For each type:
//   1. the generated PubSubType::deserialize must not touch memory it does not own (ASan) — it
//      may throw fastcdr exceptions (it catches only NotEnoughMemoryException): recorded;
//   2. the DDS layer's CheckedTypeSupport (what every Berth reader uses) must never throw;
//   3. an accepted sample must serialize again and round-trip to the same bytes' meaning.
#include "berth/common/dds.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace {

template <class Msg>
void one(const std::uint8_t* data, std::size_t size) {
  using PubSub = typename berth::dds::TypeSupportFor<Msg>::type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  {
    PubSub raw;
    Msg m;
    try {
      (void)raw.deserialize(&payload, &m);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      // escapes the generated code: why the layer wraps it (step 2)
    }
  }
  berth::dds::detail::CheckedTypeSupport<PubSub> checked;
  Msg m;
  bool ok = false;
  try {
    ok = checked.deserialize(&payload, &m);
  } catch (...) {
    std::abort();  // the layer's type support must never throw
  }
  if (!ok) return;
  eprosima::fastrtps::rtps::SerializedPayload_t out(checked.getSerializedSizeProvider(&m)());
  if (!checked.serialize(&m, &out)) std::abort();
  Msg back;
  if (!checked.deserialize(&out, &back)) std::abort();
  if (!(back == m)) {
    // NaN fields compare unequal to themselves: compare the re-serialized bytes instead.
    eprosima::fastrtps::rtps::SerializedPayload_t again(checked.getSerializedSizeProvider(&back)());
    if (!checked.serialize(&back, &again) || again.length != out.length ||
        std::memcmp(again.data, out.data, out.length) != 0) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1 << 16) return 0;
  one<berth_msgs::msg::ThrustCommand>(data, size);
  one<berth_msgs::msg::DockDetection>(data, size);
  one<berth_msgs::msg::EpisodeStatus>(data, size);
  one<berth_msgs::msg::WallSegment>(data, size);
  return 0;
}
