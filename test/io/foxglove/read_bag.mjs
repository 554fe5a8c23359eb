// Reads an MCAP file with Foxglove's readers and prints a JSON summary (used by test_foxglove.py).
//   node read_bag.mjs FILE.mcap
// Indexed read (summary, chunk indexes, message indexes) with @mcap/core, schemas parsed with
// @foxglove/rosmsg and messages decoded with @foxglove/rosmsg2-serialization; zstd chunks via fzstd.
import { open } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { decompress } from "fzstd";

const path = process.argv[2];
const handle = await open(path, "r");
const size = BigInt((await handle.stat()).size);
const readable = {
  size: async () => size,
  read: async (offset, length) => {
    const buffer = new Uint8Array(Number(length));
    await handle.read(buffer, 0, Number(length), Number(offset));
    return buffer;
  },
};
const decompressHandlers = { zstd: (data, decompressedSize) => decompress(data, new Uint8Array(Number(decompressedSize))) };
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });

const readers = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  readers.set(id, new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })));
}
const topics = {};
let last = -1n;
let ordered = true;
for await (const message of reader.readMessages()) {
  const channel = reader.channelsById.get(message.channelId);
  const decoded = readers.get(message.channelId).readMessage(message.data);
  const stamp = BigInt(decoded.header.stamp.sec) * 1000000000n + BigInt(decoded.header.stamp.nanosec);
  if (stamp !== message.logTime) throw new Error(`${channel.topic}: header stamp ${stamp} != log time ${message.logTime}`);
  if (message.logTime < last) ordered = false;
  last = message.logTime;
  const entry = (topics[channel.topic] ??= { count: 0, type: reader.schemasById.get(channel.schemaId).name,
    encoding: channel.messageEncoding, metadata: Object.fromEntries(channel.metadata), first: null, last: null });
  entry.count += 1;
  entry.first ??= decoded;
  entry.last = decoded;
}

// The same file again, streamed record by record (no summary), as a live tail would read it.
let streamed = 0;
const stream = new McapStreamReader({ decompressHandlers });
stream.append(new Uint8Array(await handle.readFile()));
for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Message") streamed += 1;
}
const metadata = {};
for await (const m of reader.readMetadata()) metadata[m.name] = Object.fromEntries(m.metadata);
await handle.close();
const replacer = (key, value) => (typeof value === "bigint" ? value.toString() : value instanceof Float64Array ? Array.from(value) : value);
console.log(JSON.stringify({ profile: reader.header.profile, library: reader.header.library, ordered, streamed,
  messageCount: reader.statistics.messageCount, chunks: reader.chunkIndexes.length, topics, metadata }, replacer));
