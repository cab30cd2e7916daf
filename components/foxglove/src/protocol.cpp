#include "berth/foxglove/protocol.hpp"

#include "berth/core/json_writer.hpp"

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <charconv>
#include <sstream>

namespace berth::foxglove {

namespace {

namespace pt = boost::property_tree;

// A JSON string literal (JsonObjectWriter escapes keys' values only).
std::string foxJsonString(const std::string& s) {
  const std::string obj = berth::JsonObjectWriter().string("s", s).str();  // {"s":"..."}
  return obj.substr(5, obj.size() - 6);
}

// Deepest [ / { nesting outside strings: property_tree's parser recurses per level, so a hostile
// "[[[[..." must be refused before it is parsed.
int foxJsonDepth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

bool foxU32(const pt::ptree& node, std::uint32_t& out) {
  if (!node.empty()) return false;  // an object or array, not a number
  const std::string& s = node.data();
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || v > 0xFFFFFFFFull) return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

ClientOp foxInvalid(std::string why) {
  ClientOp op;
  op.error = std::move(why);
  return op;
}

ClientOp foxSubscribe(const pt::ptree& root) {
  const auto subs = root.get_child_optional("subscriptions");
  if (!subs) return foxInvalid("subscribe: no \"subscriptions\" array");
  ClientOp op;
  op.kind = ClientOp::Kind::kSubscribe;
  for (const auto& [key, s] : *subs) {
    std::uint32_t id = 0, channel = 0;
    const auto id_node = s.get_child_optional("id");
    const auto ch_node = s.get_child_optional("channelId");
    if (!key.empty() || !id_node || !ch_node || !foxU32(*id_node, id) || !foxU32(*ch_node, channel)) {
      return foxInvalid("subscribe: each subscription needs \"id\" and \"channelId\", integers in [0, 2^32)");
    }
    op.subscriptions.emplace_back(id, channel);
  }
  return op;
}

ClientOp foxUnsubscribe(const pt::ptree& root) {
  const auto ids = root.get_child_optional("subscriptionIds");
  if (!ids) return foxInvalid("unsubscribe: no \"subscriptionIds\" array");
  ClientOp op;
  op.kind = ClientOp::Kind::kUnsubscribe;
  for (const auto& [key, v] : *ids) {
    std::uint32_t id = 0;
    if (!key.empty() || !foxU32(v, id)) return foxInvalid("unsubscribe: subscription ids must be integers in [0, 2^32)");
    op.unsubscriptions.push_back(id);
  }
  return op;
}

}  // namespace

const std::vector<std::string>& supportedSubprotocols() {
  static const std::vector<std::string> names = {"foxglove.sdk.v1", "foxglove.websocket.v1"};
  return names;
}

std::string chooseSubprotocol(const std::string& offered_header) {
  std::vector<std::string> offered;
  std::istringstream in(offered_header);
  for (std::string tok; std::getline(in, tok, ',');) {
    const auto a = tok.find_first_not_of(" \t");
    const auto b = tok.find_last_not_of(" \t");
    if (a != std::string::npos) offered.push_back(tok.substr(a, b - a + 1));
  }
  for (const auto& mine : supportedSubprotocols()) {
    for (const auto& o : offered) {
      if (o == mine) return mine;
    }
  }
  return {};
}

std::string serverInfoJson(const std::string& name, const std::string& session_id) {
  return berth::JsonObjectWriter()
      .string("op", "serverInfo")
      .string("name", name)
      .raw("capabilities", "[]")
      .raw("supportedEncodings", "[]")
      .raw("metadata", "{}")
      .string("sessionId", session_id)
      .str();
}

std::string advertiseJson(const std::vector<Channel>& channels) {
  std::string list = "[";
  for (const auto& c : channels) {
    if (list.size() > 1) list += ",";
    list += berth::JsonObjectWriter()
                .integer("id", c.id)
                .string("topic", c.topic)
                .string("encoding", "cdr")
                .string("schemaName", c.schema_name)
                .string("schema", c.schema)
                .string("schemaEncoding", "ros2msg")
                .str();
  }
  return berth::JsonObjectWriter().string("op", "advertise").raw("channels", list + "]").str();
}

std::string statusJson(int level, const std::string& message) {
  return "{\"op\":\"status\",\"level\":" + std::to_string(level) + ",\"message\":" + foxJsonString(message) + "}";
}

ClientOp parseClientMessage(const std::string& text) {
  constexpr int kMaxDepth = 8;
  if (foxJsonDepth(text) > kMaxDepth) return foxInvalid("message nested deeper than " + std::to_string(kMaxDepth));
  pt::ptree root;
  try {
    std::istringstream in(text);
    pt::read_json(in, root);
  } catch (const std::exception& e) {
    return foxInvalid(std::string("malformed JSON: ") + e.what());
  }
  const auto op = root.get_child_optional("op");
  if (!op || !op->empty()) return foxInvalid("no \"op\" string");
  if (op->data() == "subscribe") return foxSubscribe(root);
  if (op->data() == "unsubscribe") return foxUnsubscribe(root);
  return foxInvalid("unsupported op \"" + op->data() + "\" (this server has no capabilities beyond subscribe)");
}

std::array<std::uint8_t, kMessageDataHeaderSize> messageDataHeader(std::uint32_t subscription_id,
                                                                   std::uint64_t receive_ns) {
  std::array<std::uint8_t, kMessageDataHeaderSize> h{};
  h[0] = 0x01;
  for (int i = 0; i < 4; ++i) h[1 + i] = static_cast<std::uint8_t>(subscription_id >> (8 * i));
  for (int i = 0; i < 8; ++i) h[5 + i] = static_cast<std::uint8_t>(receive_ns >> (8 * i));
  return h;
}

}  // namespace berth::foxglove
