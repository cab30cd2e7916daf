// Small Foxglove clients for FoxgloveBridge.* (test_bridge.cpp), with the npm packages that
// Npm.InstallFoxgloveClient installs (nobody here wrote them):
//   node fox_probe.mjs NODE_MODULES ws://HOST:PORT probe
//     @foxglove/ws-protocol's FoxgloveClient over `ws`: waits for serverInfo and advertise,
//     prints "served: NAME, N channels" and exits 0; exits 1 on an error, a close or after 10 s.
//   node fox_probe.mjs NODE_MODULES ws://HOST:PORT stall TOPIC
//     a client that subscribes to TOPIC, prints "subscribed", and once the first binary frame
//     has arrived stops reading (its socket paused: the bridge's send queue for it fills) and
//     prints "stalled"; it stays connected until SIGTERM.
import { createRequire } from "node:module";
import path from "node:path";

const [modules, url, mode, topic] = process.argv.slice(2);
const require = createRequire(path.join(modules, "..", "resolve.js"));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

function probe() {
  const timer = setTimeout(() => { console.log("FAIL: no serverInfo + advertise within 10 s"); process.exit(1); }, 10000);
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  let name = null;
  client.on("serverInfo", (info) => { name = info.name; });
  client.on("advertise", (channels) => {
    clearTimeout(timer);
    console.log(`served: ${name}, ${channels.length} channels`);
    process.exit(name === "berth_foxglove" && channels.length > 0 ? 0 : 1);
  });
  client.on("error", (e) => { console.log(`FAIL: ${e.message ?? e}`); process.exit(1); });
  client.on("close", () => { console.log("FAIL: closed before advertise"); process.exit(1); });
}

function stall() {
  const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
  let frames = 0;
  ws.on("message", (data, isBinary) => {
    if (isBinary) {
      if (++frames === 1) {
        ws._socket.pause();  // reads nothing more: no frame, no ping
        console.log("stalled");
      }
      return;
    }
    const m = JSON.parse(data.toString());
    if (m.op !== "advertise") return;
    const ch = m.channels.find((c) => c.topic === topic);
    if (!ch) { console.log(`FAIL: no channel ${topic}`); process.exit(1); }
    ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: ch.id }] }));
    console.log("subscribed");
  });
  ws.on("close", () => console.log("closed by the bridge"));
  ws.on("error", (e) => console.log(`error: ${e.message ?? e}`));
  process.on("SIGTERM", () => process.exit(0));
  setInterval(() => {}, 1000);  // a paused socket alone does not keep node's event loop alive
}

if (mode === "probe") probe();
else if (mode === "stall") stall();
else { console.log(`unknown mode ${mode}`); process.exit(2); }
