// Decode every message of an MCAP bag with Foxglove's own TypeScript stack and print a JSON
// report on stdout (used by tests/test_foxglove_decode.py; see bags/README.md).
//
//   node decode.mjs BAG.mcap [--values TOPIC]...
//
// 1. file order (McapStreamReader, CRCs checked): every record read in order, messages counted
//    per topic, log times checked to be non-decreasing in file order;
// 2. decoding as Foxglove does it (McapIndexedReader, as for a seekable file): each channel's
//    schema text parsed with @foxglove/rosmsg `parse(text, {ros2: true})`, every message read
//    with @foxglove/rosmsg2-serialization's MessageReader, then written back with its
//    MessageWriter and compared with the original bytes (a field decoded with a wrong type or
//    offset does not survive the round trip).
//
// Report: {library versions, topics: {topic: {type, count, file_order_count, decoded,
// failures, roundtrip_mismatches, schema_error, first_error, first}}, totals, file_order}.
// `first` is the first decoded message of the topic; with `--values TOPIC`, `values[TOPIC]` lists
// every decoded message of that topic with its log time, in log-time order (bigint -> number
// when exact, else string; typed arrays -> arrays; float64 values print exactly).  Exit code 0 whenever a report was printed; 2 on bad usage
// or an unreadable file (message on stderr).

import { readFileSync } from "node:fs";
import { readFile } from "node:fs/promises";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";

// the versions actually installed (package.json pins them; some packages export no package.json)
const versions = Object.fromEntries(
  ["@mcap/core", "@foxglove/rosmsg", "@foxglove/rosmsg2-serialization", "@foxglove/wasm-zstd"].map(
    (name) => [
      name,
      JSON.parse(readFileSync(new URL(`node_modules/${name}/package.json`, import.meta.url))).version,
    ],
  ),
);

function toJson(value) {
  return JSON.stringify(
    value,
    (_key, v) => {
      if (typeof v === "bigint") {
        return v <= BigInt(Number.MAX_SAFE_INTEGER) && v >= BigInt(Number.MIN_SAFE_INTEGER)
          ? Number(v)
          : v.toString();
      }
      if (ArrayBuffer.isView(v) && !(v instanceof DataView)) {
        return Array.from(v, (x) => (typeof x === "bigint" ? Number(x) : x));
      }
      return v;
    },
  );
}

function equalBytes(a, b) {
  if (a.byteLength !== b.byteLength) return false;
  for (let i = 0; i < a.byteLength; i++) if (a[i] !== b[i]) return false;
  return true;
}

async function main() {
  const args = process.argv.slice(2);
  const path = args.shift();
  const wanted = new Set();
  while (args.length >= 2 && args[0] === "--values") {
    args.shift();
    wanted.add(args.shift());
  }
  if (path === undefined || path.startsWith("-") || args.length > 0) {
    process.stderr.write("usage: node decode.mjs BAG.mcap [--values TOPIC]...\n");
    return 2;
  }
  const values = Object.fromEntries([...wanted].map((topic) => [topic, []]));
  let bytes;
  try {
    bytes = new Uint8Array(await readFile(path));
  } catch (err) {
    process.stderr.write(`decode.mjs: cannot read ${path}: ${err.message}\n`);
    return 2;
  }
  await zstd.isLoaded;
  const decompressHandlers = {
    zstd: (buffer, decompressedSize) => zstd.decompress(buffer, Number(decompressedSize)),
  };

  // -- 1. every record in file order ---------------------------------------------------------
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const fileOrder = { messages: 0, backwards: 0, first_backwards: null };
  const streamChannels = new Map();
  const fileCounts = new Map();
  let last = null;
  for (let rec; (rec = stream.nextRecord()) !== undefined; ) {
    if (rec.type === "Channel") {
      streamChannels.set(rec.id, rec.topic);
    } else if (rec.type === "Message") {
      const topic = streamChannels.get(rec.channelId);
      fileCounts.set(topic, (fileCounts.get(topic) ?? 0) + 1);
      fileOrder.messages++;
      if (last !== null && rec.logTime < last.logTime) {
        fileOrder.backwards++;
        fileOrder.first_backwards ??= {
          topic,
          log_time: rec.logTime,
          after_topic: last.topic,
          after_log_time: last.logTime,
        };
      } else {
        last = { topic, logTime: rec.logTime };
      }
    }
  }
  if (!stream.done()) {
    process.stderr.write(`decode.mjs: ${path}: the stream reader did not reach the footer\n`);
    return 2;
  }

  // -- 2. decode as Foxglove does ------------------------------------------------------------
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const codecs = new Map(); // schema id -> {reader, writer} | {error}
  const topics = {};
  for (const ch of reader.channelsById.values()) {
    const schema = reader.schemasById.get(ch.schemaId);
    const entry = {
      type: schema?.name ?? "",
      schema_encoding: schema?.encoding ?? "",
      message_encoding: ch.messageEncoding,
      count: 0,
      file_order_count: fileCounts.get(ch.topic) ?? 0,
      decoded: 0,
      failures: 0,
      roundtrip_mismatches: 0,
      schema_error: null,
      first_error: null,
      first: null,
    };
    topics[ch.topic] = entry;
    if (schema === undefined || schema.encoding !== "ros2msg" || ch.messageEncoding !== "cdr") {
      entry.schema_error = `not ros2msg/cdr: schema ${schema?.encoding} message ${ch.messageEncoding}`;
      continue;
    }
    if (!codecs.has(schema.id)) {
      try {
        const defs = parse(new TextDecoder().decode(schema.data), { ros2: true });
        codecs.set(schema.id, { reader: new MessageReader(defs), writer: new MessageWriter(defs) });
      } catch (err) {
        codecs.set(schema.id, { error: String(err.message ?? err) });
      }
    }
    const codec = codecs.get(schema.id);
    if (codec.error !== undefined) entry.schema_error = codec.error;
  }
  for await (const msg of reader.readMessages({ validateCrcs: true })) {
    const ch = reader.channelsById.get(msg.channelId);
    const entry = topics[ch.topic];
    const codec = codecs.get(ch.schemaId);
    entry.count++;
    if (codec === undefined || codec.error !== undefined) {
      entry.failures++;
      continue;
    }
    try {
      const value = codec.reader.readMessage(msg.data);
      entry.decoded++;
      if (entry.first === null) entry.first = { log_time: msg.logTime, message: value };
      values[ch.topic]?.push({ log_time: msg.logTime, message: value });
      const again = codec.writer.writeMessage(value);
      if (!equalBytes(again, msg.data)) {
        entry.roundtrip_mismatches++;
        entry.first_error ??= `re-serialized ${again.byteLength} bytes differ from the ` +
          `${msg.data.byteLength} recorded (log time ${msg.logTime})`;
      }
    } catch (err) {
      entry.failures++;
      entry.first_error ??= `log time ${msg.logTime}: ${err.message ?? err}`;
    }
  }
  const entries = Object.values(topics);
  const sum = (key) => entries.reduce((n, t) => n + t[key], 0);
  const report = {
    versions,
    path,
    topics,
    totals: {
      topics: entries.length,
      messages: sum("count"),
      decoded: sum("decoded"),
      failures: sum("failures"),
      roundtrip_mismatches: sum("roundtrip_mismatches"),
      schema_errors: entries.filter((t) => t.schema_error !== null).length,
      statistics_message_count: reader.statistics?.messageCount ?? null,
    },
    file_order: fileOrder,
    values,
  };
  process.stdout.write(toJson(report) + "\n");
  return 0;
}

process.exitCode = await main();
