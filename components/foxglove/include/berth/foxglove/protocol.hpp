// The Foxglove WebSocket protocol (foxglove.websocket.v1 / foxglove.sdk.v1) as Berth's bridge
// speaks it, without any transport: the JSON the server sends (serverInfo, advertise, status),
// the parsing of what a client sends (subscribe, unsubscribe; anything else is an error the
// server answers with a status), and the binary messageData frame header. DDS-free and
// WebSocket-free, so it is unit-tested on its own.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace berth::foxglove {

/// The subprotocol names a client may offer, newest first; the server answers with the first
/// of its own list that the client offered.
const std::vector<std::string>& supportedSubprotocols();
/// The subprotocol to answer for a Sec-WebSocket-Protocol header ("a, b"); empty if none fits.
std::string chooseSubprotocol(const std::string& offered_header);

struct Channel {
  std::uint32_t id = 0;
  std::string topic;        ///< ROS 2 name, e.g. /scan
  std::string schema_name;  ///< pkg/msg/Name
  std::string schema;       ///< ros2msg text with its dependencies (record::ros2msgDefinition)
};

namespace status_level {
constexpr int kInfo = 0, kWarning = 1, kError = 2;
}

std::string serverInfoJson(const std::string& name, const std::string& session_id);
std::string advertiseJson(const std::vector<Channel>& channels);
std::string statusJson(int level, const std::string& message);

/// A client's text message, parsed.
struct ClientOp {
  enum class Kind { kSubscribe, kUnsubscribe, kInvalid } kind = Kind::kInvalid;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscriptions;  ///< (subscription id, channel id)
  std::vector<std::uint32_t> unsubscriptions;                          ///< subscription ids
  std::string error;  ///< kInvalid: why (malformed JSON, unknown op, bad field)
};
/// Never throws: malformed or hostile input (deep nesting, wrong types, ids out of u32 range)
/// gives kInvalid with a message for the status reply.
ClientOp parseClientMessage(const std::string& text);

/// messageData header: opcode 0x01, subscription id (u32 LE), receive time (u64 ns LE); the
/// payload (the sample's CDR with its encapsulation header) follows.
constexpr std::size_t kMessageDataHeaderSize = 13;
std::array<std::uint8_t, kMessageDataHeaderSize> messageDataHeader(std::uint32_t subscription_id,
                                                                   std::uint64_t receive_ns);

}  // namespace berth::foxglove
