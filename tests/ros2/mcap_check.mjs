// A reader nobody here wrote: Foxglove's @mcap/core McapIndexedReader (through @mcap/nodejs's
// FileHandleReadable, zstd chunks through @foxglove/wasm-zstd) opens each bag's .mcap that
// berth_record wrote and checks it as rosbag2_storage_mcap writes bags:
//   profile ros2; every schema ros2msg, its text starting with the type's first field line;
//   every channel cdr with offered_qos_profiles metadata; every message readable with CRCs
//   validated; per-topic counts equal to metadata.yaml's (and to the Statistics record).
// usage: node mcap_check.mjs NODE_MODULES_DIR BAG_DIR [BAG_DIR ...]    (exit 0: all good)
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const [modules, ...bags] = process.argv.slice(2);
if (!modules || bags.length === 0) {
  console.error("usage: node mcap_check.mjs NODE_MODULES_DIR BAG_DIR [BAG_DIR ...]");
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(modules), "noop.js"));
const { McapIndexedReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const zstd = require("@foxglove/wasm-zstd");

// The first field line of each recorded type's .msg text (what its ros2msg schema starts with,
// comments aside).
const FIRST_FIELD = {
  "rosgraph_msgs/msg/Clock": "builtin_interfaces/Time clock",
  "sensor_msgs/msg/LaserScan": "std_msgs/Header header",
  "nav_msgs/msg/Odometry": "std_msgs/Header header",
  "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms",
  "berth_msgs/msg/EpisodeStatus": "uint8 STATE_RUNNING=0",
  "berth_msgs/msg/ThrustCommand": "uint8 MODE_DOCKING=0",
  "berth_msgs/msg/DockDetection": "std_msgs/Header header",
  "visualization_msgs/msg/MarkerArray": "Marker[] markers",
  "nav_msgs/msg/Path": "std_msgs/Header header",
  "berth_msgs/msg/ThrusterStatus": "uint8 FAULT_NONE=0",
  "std_msgs/msg/Bool": "bool data",
};

// metadata.yaml (rosbag2 v5 as berth_record writes it): storage file and per-topic counts.
function readMetadata(bag) {
  const text = fs.readFileSync(path.join(bag, "metadata.yaml"), "utf8");
  const storage = /storage_identifier: (\S+)/.exec(text)?.[1];
  const file = /relative_file_paths:\n\s+- (\S+)/.exec(text)?.[1];
  const counts = new Map();
  const re = /- topic_metadata:\n\s+name: (\S+)\n(?:\s+\w+: .*\n)*?\s+message_count: (\d+)/g;
  for (let m; (m = re.exec(text)) !== null; ) counts.set(m[1], Number(m[2]));
  return { storage, file, counts };
}

function firstFieldLine(text) {
  return text.split("\n").map((l) => l.split("#")[0].trim()).find((l) => l.length > 0);
}

async function checkBag(bag, fail) {
  const meta = readMetadata(bag);
  if (meta.storage !== "mcap") fail(`${bag}: storage_identifier ${meta.storage}, expected mcap`);
  if (!meta.file?.endsWith(".mcap")) return fail(`${bag}: no .mcap in relative_file_paths`);
  const handle = await fs.promises.open(path.join(bag, meta.file), "r");
  try {
    const reader = await McapIndexedReader.Initialize({
      readable: new FileHandleReadable(handle),
      decompressHandlers: { zstd: (buf, size) => zstd.decompress(buf, Number(size)) },
    });
    if (reader.header.profile !== "ros2") fail(`${bag}: profile '${reader.header.profile}', expected ros2`);
    for (const s of reader.schemasById.values()) {
      if (s.encoding !== "ros2msg") fail(`${bag}: schema ${s.name}: encoding '${s.encoding}', expected ros2msg`);
      const want = FIRST_FIELD[s.name];
      const got = firstFieldLine(new TextDecoder().decode(s.data));
      if (want === undefined) fail(`${bag}: unexpected schema ${s.name}`);
      else if (got !== want) fail(`${bag}: schema ${s.name} starts with '${got}', expected '${want}'`);
    }
    const topics = new Map();
    for (const c of reader.channelsById.values()) {
      topics.set(c.id, c.topic);
      if (c.messageEncoding !== "cdr") fail(`${bag}: channel ${c.topic}: encoding '${c.messageEncoding}'`);
      const qos = c.metadata.get("offered_qos_profiles") ?? "";
      if (!qos.includes("reliability:")) fail(`${bag}: channel ${c.topic}: no offered_qos_profiles metadata`);
      if (!reader.schemasById.has(c.schemaId)) fail(`${bag}: channel ${c.topic}: unknown schema ${c.schemaId}`);
    }
    const counts = new Map();
    let last = -1n;
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      const topic = topics.get(m.channelId);
      counts.set(topic, (counts.get(topic) ?? 0) + 1);
      if (m.logTime < last) fail(`${bag}: messages not in log-time order`);
      last = m.logTime;
      if (m.data.length < 4 || m.data[0] !== 0 || m.data[1] !== 1) fail(`${bag}: ${topic}: not CDR_LE data`);
    }
    for (const [topic, n] of meta.counts) {
      if ((counts.get(topic) ?? 0) !== n) fail(`${bag}: ${topic}: ${counts.get(topic) ?? 0} messages, metadata.yaml says ${n}`);
    }
    if (counts.size !== meta.counts.size) fail(`${bag}: ${counts.size} topics with messages, metadata.yaml lists ${meta.counts.size}`);
    const total = [...counts.values()].reduce((a, b) => a + b, 0);
    if (reader.statistics && Number(reader.statistics.messageCount) !== total) fail(`${bag}: Statistics disagree`);
    const compression = [...new Set(reader.chunkIndexes.map((c) => c.compression || "none"))].join(",");
    console.log(`${bag}: ok: profile ros2, ${reader.schemasById.size} schemas, ${topics.size} channels, ` +
                `${total} messages in ${reader.chunkIndexes.length} chunks (${compression}), CRCs valid`);
  } finally {
    await handle.close();
  }
}

await zstd.isLoaded;
let failures = 0;
const fail = (msg) => {
  ++failures;
  console.error("FAIL " + msg);
};
for (const bag of bags) {
  try {
    await checkBag(bag, fail);
  } catch (e) {
    fail(`${bag}: ${e.message ?? e}`);
  }
}
process.exit(failures === 0 ? 0 : 1);
