// The Foxglove protocol pieces without a socket: subprotocol choice, the server's JSON, the
// parsing of hostile client messages, and the messageData header's bytes.
#include "berth/foxglove/protocol.hpp"

#include <gtest/gtest.h>

namespace bf = berth::foxglove;

TEST(FoxgloveProtocol, ChoosesASubprotocolTheClientOffered) {
  EXPECT_EQ(bf::chooseSubprotocol("foxglove.websocket.v1"), "foxglove.websocket.v1");
  EXPECT_EQ(bf::chooseSubprotocol("foxglove.sdk.v1"), "foxglove.sdk.v1");
  EXPECT_EQ(bf::chooseSubprotocol("foxglove.websocket.v1, foxglove.sdk.v1"), "foxglove.sdk.v1");
  EXPECT_EQ(bf::chooseSubprotocol("chat,  foxglove.websocket.v1 "), "foxglove.websocket.v1");
  EXPECT_EQ(bf::chooseSubprotocol(""), "");
  EXPECT_EQ(bf::chooseSubprotocol("foxglove.websocket.v2"), "");
}

TEST(FoxgloveProtocol, AdvertiseCarriesEscapedSchemas) {
  const std::string a = bf::advertiseJson({{3, "/scan", "sensor_msgs/msg/LaserScan", "float32 a # \"x\"\nint8 b"}});
  EXPECT_EQ(a, "{\"op\":\"advertise\",\"channels\":[{\"id\":3,\"topic\":\"/scan\",\"encoding\":\"cdr\","
               "\"schemaName\":\"sensor_msgs/msg/LaserScan\",\"schema\":\"float32 a # \\\"x\\\"\\u000aint8 b\","
               "\"schemaEncoding\":\"ros2msg\"}]}");
  EXPECT_EQ(bf::statusJson(bf::status_level::kError, "bad \"op\""),
            "{\"op\":\"status\",\"level\":2,\"message\":\"bad \\\"op\\\"\"}");
  EXPECT_NE(bf::serverInfoJson("berth_foxglove", "1").find("\"capabilities\":[]"), std::string::npos);
}

TEST(FoxgloveProtocol, ParsesSubscribeAndUnsubscribe) {
  auto op = bf::parseClientMessage(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":2},{"id":4294967295,"channelId":11}]})");
  ASSERT_EQ(op.kind, bf::ClientOp::Kind::kSubscribe) << op.error;
  ASSERT_EQ(op.subscriptions.size(), 2u);
  EXPECT_EQ(op.subscriptions[1], std::make_pair(4294967295u, 11u));
  op = bf::parseClientMessage(R"({"op":"unsubscribe","subscriptionIds":[7, 8]})");
  ASSERT_EQ(op.kind, bf::ClientOp::Kind::kUnsubscribe) << op.error;
  EXPECT_EQ(op.unsubscriptions, (std::vector<std::uint32_t>{7, 8}));
}

TEST(FoxgloveProtocol, RejectsHostileMessagesWithAReason) {
  for (const std::string& bad : {
           std::string("{\"op\":\"subscribe\""),                                     // truncated
           std::string("not json"),                                                 //
           std::string("[1,2]"),                                                    // no op
           std::string(R"({"op":{"x":1}})"),                                        // op not a string
           std::string(R"({"op":"advertise","channels":[]})"),                      // a capability we lack
           std::string(R"({"op":"subscribe"})"),                                    // no list
           std::string(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})"),
           std::string(R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})"),
           std::string(R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})"),
           std::string(R"({"op":"subscribe","subscriptions":[{"id":[1],"channelId":1}]})"),
           std::string(R"({"op":"unsubscribe","subscriptionIds":["x"]})"),
           std::string(100000, '[') + std::string(100000, ']'),                     // deep nesting
       }) {
    const auto op = bf::parseClientMessage(bad);
    EXPECT_EQ(op.kind, bf::ClientOp::Kind::kInvalid) << bad.substr(0, 80);
    EXPECT_FALSE(op.error.empty()) << bad.substr(0, 80);
  }
}

TEST(FoxgloveProtocol, MessageDataHeaderIsLittleEndian) {
  const auto h = bf::messageDataHeader(0x04030201u, 0x0c0b0a0908070605ull);
  const std::array<std::uint8_t, 13> want = {1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  EXPECT_EQ(h, want);
}
