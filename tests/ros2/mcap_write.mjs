// The other direction: Foxglove's @mcap/core McapWriter writes an MCAP file that Berth's reader
// must read (test_mcap_node.cpp checks every message). Chunked (4 KiB), indexed, with summary
// offsets, statistics and a Metadata record; zstd chunks through @foxglove/wasm-zstd, or none, or
// no chunks at all ("unchunked": messages in the data section, no chunk or message indexes).
// Message k: channel /b if k % 3 == 0 else /a, log_time 1000 + k, publish_time 2000 + k,
// sequence k, 20 + k % 13 bytes, byte i = (31 k + i % 7) & 0xFF.
// usage: node mcap_write.mjs NODE_MODULES_DIR OUT.mcap none|zstd|unchunked COUNT
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const [modules, out, compression, count] = process.argv.slice(2);
if (!modules || !out || !["none", "zstd", "unchunked"].includes(compression) || !(Number(count) > 0)) {
  console.error("usage: node mcap_write.mjs NODE_MODULES_DIR OUT.mcap none|zstd|unchunked COUNT");
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(modules), "noop.js"));
const { McapWriter } = require("@mcap/core");
const { FileHandleWritable } = require("@mcap/nodejs");
const zstd = require("@foxglove/wasm-zstd");
await zstd.isLoaded;

const handle = await fs.promises.open(out, "w");
const writer = new McapWriter({
  writable: new FileHandleWritable(handle),
  chunkSize: 4096,
  useChunks: compression !== "unchunked",
  compressChunk:
    compression === "zstd" ? (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }) : undefined,
});
await writer.start({ profile: "ros2", library: "@mcap/core McapWriter" });
const text = new TextEncoder().encode("uint8[] data\n");
const schemaId = await writer.registerSchema({ name: "test_msgs/msg/Bytes", encoding: "ros2msg", data: text });
const a = await writer.registerChannel({ topic: "/a", messageEncoding: "cdr", schemaId, metadata: new Map() });
const b = await writer.registerChannel({
  topic: "/b", messageEncoding: "cdr", schemaId, metadata: new Map([["offered_qos_profiles", "- depth: 1"]]),
});
for (let k = 0; k < Number(count); ++k) {
  const data = new Uint8Array(20 + (k % 13));
  for (let i = 0; i < data.length; ++i) data[i] = (31 * k + (i % 7)) & 0xff;
  await writer.addMessage({
    channelId: k % 3 === 0 ? b : a, sequence: k, logTime: BigInt(1000 + k), publishTime: BigInt(2000 + k), data,
  });
}
await writer.addMetadata({ name: "berth_test", metadata: new Map([["written_by", "mcap_write.mjs"]]) });
await writer.end();
await handle.close();
console.log(`${out}: ${count} messages (${compression})`);
