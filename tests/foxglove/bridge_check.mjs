// A Foxglove client nobody here wrote, against berth_foxglove during a docking run:
//   node bridge_check.mjs NODE_MODULES ws://127.0.0.1:PORT OUT.json LAYOUT.json
// Clients: "main" (@foxglove/ws-protocol's FoxgloveClient over `ws`) parses every advertised
// schema with @foxglove/rosmsg, subscribes to /scan, /odom, /dock/detection, /mppi/path and
// /episode and decodes each frame with @foxglove/rosmsg2-serialization's MessageReader; 20
// clients at once subscribe to every channel (half offer foxglove.sdk.v1, half
// foxglove.websocket.v1); hostile ones send malformed JSON, unknown ids and a binary frame
// (each must get an error status and stay served), a 2 MiB frame (must be dropped), stop
// reading (must not stall anybody), offer no subprotocol (must be refused).
// Prints "ready" once every client is connected and subscribed; on SIGTERM checks everything,
// prints one line per check and the latency (bridge reception -> this client; informational: here
// one node process runs all 24 clients of a lockstep run at full speed), writes OUT.json, exits 0 only if all passed.
import { createRequire } from "node:module";
import { readFileSync, writeFileSync } from "node:fs";
import path from "node:path";

const [modules, url, outFile, layoutFile] = process.argv.slice(2);
const require = createRequire(path.join(modules, "..", "resolve.js"));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

const WANTED = ["/scan", "/odom", "/dock/detection", "/mppi/path", "/episode"];
const TRUE_DOCK = [10, -5];
const nowNs = () => BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e6));

// --- the main client: schemas, decoding, values, latency -----------------------------------
const main = { channels: [], schemaErrors: [], readers: new Map(), subTopic: new Map(), samples: {},
               failures: [], latencyMs: {}, nearDock: 0, pathsWithPoses: 0, lastEpisode: null, serverInfo: null, ready: false };
for (const t of WANTED) { main.samples[t] = 0; main.latencyMs[t] = []; }

function checkSample(topic, m) {
  const fail = (why) => { if (main.failures.length < 20) main.failures.push(`${topic}: ${why}`); };
  if (topic === "/scan") {
    if (m.ranges.length !== 3600) fail(`${m.ranges.length} ranges, expected 3600`);
    if (m.header.frame_id !== "lidar") fail(`frame_id '${m.header.frame_id}'`);
  } else if (topic === "/odom") {
    if (m.header.frame_id !== "map" || m.child_frame_id !== "base_link") fail(`frames ${m.header.frame_id}/${m.child_frame_id}`);
  } else if (topic === "/dock/detection") {
    if (m.header.frame_id !== "map") fail(`frame_id '${m.header.frame_id}'`);
    if (m.detected && Math.hypot(m.center.x - TRUE_DOCK[0], m.center.y - TRUE_DOCK[1]) < 0.5) main.nearDock++;
  } else if (topic === "/mppi/path") {
    if (m.header.frame_id !== "map") fail(`frame_id '${m.header.frame_id}'`);
    if (m.poses.length > 0) main.pathsWithPoses++;  // empty while idle (before the start, after docking)
  } else if (topic === "/episode") {
    main.lastEpisode = m;
  }
}

function startMain() {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  client.on("serverInfo", (info) => { main.serverInfo = info; });
  client.on("advertise", (channels) => {
    for (const ch of channels) {
      main.channels.push(ch);
      try {
        if (ch.encoding !== "cdr" || ch.schemaEncoding !== "ros2msg") throw new Error(`encoding ${ch.encoding}/${ch.schemaEncoding}`);
        main.readers.set(ch.id, new MessageReader(parse(ch.schema, { ros2: true })));
      } catch (e) {
        main.schemaErrors.push(`${ch.topic} (${ch.schemaName}): ${e.message}`);
      }
      if (WANTED.includes(ch.topic)) main.subTopic.set(client.subscribe(ch.id), ch);
    }
    main.ready = true;
    maybeReady();
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const t = nowNs();
    const ch = main.subTopic.get(subscriptionId);
    if (!ch) return main.failures.push(`frame for unknown subscription ${subscriptionId}`);
    main.samples[ch.topic]++;
    main.latencyMs[ch.topic].push(Number(t - timestamp) / 1e6);
    try {
      checkSample(ch.topic, main.readers.get(ch.id).readMessage(data));
    } catch (e) {
      main.failures.push(`${ch.topic}: decode failed: ${e.message}`);
    }
  });
  client.on("error", (e) => main.failures.push(`main client error: ${e.message ?? e}`));
  client.on("close", () => { main.closed = true; });
}

// --- 20 clients at once ---------------------------------------------------------------------
const crowd = [];
function startCrowd(n) {
  for (let k = 0; k < n; k++) {
    const proto = k % 2 ? "foxglove.websocket.v1" : "foxglove.sdk.v1";
    const c = { proto, frames: 0, ready: false, negotiated: null, closed: false };
    const ws = new WebSocket(url, [proto]);
    ws.on("open", () => { c.negotiated = ws.protocol; });
    const client = new FoxgloveClient({ ws });
    client.on("advertise", (channels) => { for (const ch of channels) client.subscribe(ch.id); c.ready = true; maybeReady(); });
    client.on("message", () => { c.frames++; });
    client.on("close", () => { c.closed = true; });
    client.on("error", () => {});
    crowd.push(c);
  }
}

// --- hostile clients --------------------------------------------------------------------------
const hostile = { errorStatuses: 0, rudeFramesAfter: 0, rudeClosed: false, hugeClosedCode: null,
                  stalledFrames: 0, refused: null };
function startRude() {
  const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
  let sentBad = false;
  ws.on("message", (data, isBinary) => {
    if (isBinary) { if (sentBad) hostile.rudeFramesAfter++; return; }
    const m = JSON.parse(data.toString());
    if (m.op === "status" && m.level === 2) hostile.errorStatuses++;
    if (m.op !== "advertise") return;
    const clock = m.channels.find((c) => c.topic === "/clock");
    for (const bad of ["{not json", "[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]", '{"op":"fly"}',
      '{"op":"subscribe","subscriptions":[{"id":1,"channelId":99999}]}',
      '{"op":"unsubscribe","subscriptionIds":[42]}',
      '{"op":"subscribe","subscriptions":[{"id":"x","channelId":1}]}']) ws.send(bad);
    ws.send(Buffer.from([1, 2, 3, 4, 5]), { binary: true });
    ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: clock.id }] }));
    ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: clock.id }] }));  // duplicate id
    sentBad = true;
  });
  ws.on("close", () => { hostile.rudeClosed = true; });
  ws.on("error", () => {});
}

function startHuge() {
  const ws = new WebSocket(url, ["foxglove.sdk.v1"]);
  ws.on("open", () => ws.send("x".repeat(2 << 20)));
  ws.on("close", (code) => { hostile.hugeClosedCode = code; });
  ws.on("error", () => {});
}

function startStalled() {
  const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
  ws.on("message", (data, isBinary) => {
    if (isBinary) { if (++hostile.stalledFrames === 1) ws._socket.pause(); return; }  // reads nothing more
    const m = JSON.parse(data.toString());
    if (m.op === "advertise") {
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: m.channels.map((c, i) => ({ id: i, channelId: c.id })) }));
    }
  });
  ws.on("error", () => {});
}

function startRefused() {
  const ws = new WebSocket(url);  // no subprotocol: not a Foxglove client
  ws.on("unexpected-response", (_req, res) => { hostile.refused = res.statusCode; ws.terminate(); });
  ws.on("open", () => { hostile.refused = "accepted"; ws.close(); });
  ws.on("error", () => {});
}

function maybeReady() {
  if (main.ready && crowd.length && crowd.every((c) => c.ready) && !maybeReady.done) {
    maybeReady.done = true;
    console.log(`ready: main + ${crowd.length} clients subscribed; ${main.channels.length} channels advertised`);
  }
}

// Every "/topic.field[i].sub" of the layout's plots names a field of the advertised schema.
function layoutProblems() {
  const problems = [];
  const defsOf = new Map(main.channels.map((c) => [c.topic, parse(c.schema, { ros2: true })]));
  const text = readFileSync(layoutFile, "utf8");
  for (const [, p] of text.matchAll(/"(?:value|topicPath)": "([^"]+)"/g)) {
    const [topic, ...fields] = p.replace(/\[\d+\]/g, "").split(".");
    const defs = defsOf.get(topic);
    if (!defs) { problems.push(`${p}: no channel ${topic}`); continue; }
    let def = defs[0];
    for (const f of fields) {
      const field = def?.definitions.find((d) => d.name === f);
      if (!field) { problems.push(`${p}: no field ${f}`); def = null; break; }
      def = field.isComplex ? defs.find((d) => d.name === field.type) : null;
    }
  }
  const topics = JSON.parse(text).configById["3D!berth"].topics;
  for (const t of Object.keys(topics)) if (!defsOf.has(t)) problems.push(`3D panel: no channel ${t}`);
  return problems;
}

// --- verdict ------------------------------------------------------------------------------------
const quantile = (v, q) => { const s = [...v].sort((a, b) => a - b); return s.length ? s[Math.floor(q * (s.length - 1))] : NaN; };

function verdict() {
  const checks = [];
  const check = (ok, what) => checks.push({ ok: !!ok, what });
  check(main.serverInfo && main.serverInfo.name === "berth_foxglove", `serverInfo from ${main.serverInfo?.name}`);
  check(main.channels.length >= 11 && main.schemaErrors.length === 0,
        `${main.channels.length} channels, every schema parses with @foxglove/rosmsg ${main.schemaErrors.join("; ")}`);
  for (const t of WANTED.slice(0, 4)) check(main.samples[t] >= 20, `${t}: ${main.samples[t]} samples decoded (>= 20)`);
  check(main.failures.length === 0, `decoded values as expected ${main.failures.slice(0, 5).join("; ")}`);
  check(main.pathsWithPoses >= 20, `${main.pathsWithPoses} /mppi/path samples with poses (>= 20)`);
  check(main.nearDock >= 5, `${main.nearDock} detections within 0.5 m of the true dock (10, -5)`);
  check(!main.closed, "main client still connected");
  const lp = layoutProblems();
  check(lp.length === 0, `every topic and field of the layout is advertised ${lp.join("; ")}`);
  const served = crowd.filter((c) => c.frames >= 50 && !c.closed && c.negotiated === c.proto).length;
  check(served === crowd.length, `${served}/${crowd.length} concurrent clients served (each its subprotocol, >= 50 frames)`);
  check(hostile.errorStatuses >= 7, `malformed JSON, unknown ids, binary frame: ${hostile.errorStatuses} error statuses (>= 7)`);
  check(hostile.rudeFramesAfter > 0 && !hostile.rudeClosed, `the rude client is still served (${hostile.rudeFramesAfter} frames after)`);
  check(hostile.hugeClosedCode !== null, `2 MiB frame: connection closed (code ${hostile.hugeClosedCode})`);
  check(hostile.stalledFrames >= 1, "the stalled client subscribed, then stopped reading");
  check(hostile.refused === 400, `no subprotocol: refused (${hostile.refused})`);
  const all = Object.values(main.latencyMs).flat();
  const latency = { median_ms: quantile(all, 0.5), p99_ms: quantile(all, 0.99), samples: all.length };
  for (const t of WANTED.slice(0, 4)) latency[t] = { median_ms: quantile(main.latencyMs[t], 0.5), p99_ms: quantile(main.latencyMs[t], 0.99) };
  return { checks, latency, samples: main.samples, episode: main.lastEpisode?.state ?? null };
}

process.on("SIGTERM", () => {
  const r = verdict();
  for (const c of r.checks) console.log(`${c.ok ? "ok" : "FAIL"}: ${c.what}`);
  console.log(`latency: median ${r.latency.median_ms.toFixed(3)} ms, p99 ${r.latency.p99_ms.toFixed(3)} ms over ${r.latency.samples} frames`);
  writeFileSync(outFile, JSON.stringify(r, null, 1));
  process.exit(r.checks.every((c) => c.ok) ? 0 : 1);
});

startMain();
startCrowd(20);
startRude();
startHuge();
startStalled();
startRefused();
