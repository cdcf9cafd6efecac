// Reads an MCAP recording of mrlc_topic with the libraries Foxglove Studio uses: @mcap/core (the reference
// reader: structure, CRCs, summary, indexes), @foxglove/omgidl-parser and @foxglove/omgidl-serialization (the
// `omgidl` schemas and their `cdr` messages). CommonJS and nothing newer than Node 18 (Debian 12's nodejs).
//
//   node check_recording.cjs FILE.mcap [--steps STEPS.CSV --trials K [--steps-topics T,...] [--true-state-measured]]
//                            [--expect-topic TOPIC=COUNT ...] [--values TOPIC=JSONL] [--contiguous TOPIC ...]
//                            [--metadata-counts NAME] [--no-summary]
//
// Always: the file reads through McapStreamReader (every record, every chunk CRC) and McapIndexedReader
// (footer, summary CRC, chunk and message indexes); Data End holds the CRC of the data section; every
// schema parses and yields a reader; every message decodes; the statistics count what was read.
// --steps: joint_state, servo_command and plant_trace equal the run's steps.csv exactly, every step of
// trials 0..K-1 (doubles compared as the numbers the CSV text reads back to: exactly, no tolerance);
// --steps-topics names the topics (leaves) to compare, of joint_state, servo_command, plant_trace and
// force_trace (f_hat against f_1..3); --true-state-measured: plant_trace's true_state equals the measured
// state too (a run with exact sensors: steps.csv has no column of the true state).
// --contiguous: that topic's sequence numbers are 1, 2, ..., n (n messages: every sample its writer sent).
// --metadata-counts NAME: the Metadata record NAME holds messages.<topic> for every channel, equal to the
// statistics (the writer's own count of what it wrote), and lost.<topic> where it has one, equal to the
// gaps between the sequence numbers of the topic's messages in the file (one writer a topic).
// --no-summary: a file cut short (a killed recorder): only the stream reader, up to where the file ends;
// every complete record reads, every message in it decodes; the summary checks are skipped.
// --expect-topic: that topic has exactly COUNT messages (COUNT "+": at least one).
// --values: the decoded messages of TOPIC equal, in order, the JSON objects of the file (one a line).
// Prints one line per check and "N passed, 0 failed" at the end; exit 1 at the first failure.
"use strict";

const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const { crc32 } = require("@foxglove/crc");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");

let passed = 0;
function check(ok, what) {
  if (!ok) {
    console.error("FAIL: " + what);
    console.log(passed + " passed, 1 failed");
    process.exit(1);
  }
  ++passed;
  console.log("ok: " + what);
}

function parseArgs(argv) {
  const args = { file: argv[0], expect: [], values: [], contiguous: [], stepsTopics: ["joint_state", "servo_command", "plant_trace"] };
  for (let i = 1; i < argv.length; ++i) {
    if (argv[i] === "--steps") args.steps = argv[++i];
    else if (argv[i] === "--trials") args.trials = Number(argv[++i]);
    else if (argv[i] === "--expect-topic") args.expect.push(argv[++i]);
    else if (argv[i] === "--values") args.values.push(argv[++i]);
    else if (argv[i] === "--steps-topics") args.stepsTopics = argv[++i].split(",");
    else if (argv[i] === "--true-state-measured") args.trueStateMeasured = true;
    else if (argv[i] === "--contiguous") args.contiguous.push(argv[++i]);
    else if (argv[i] === "--metadata-counts") args.metadataCounts = argv[++i];
    else if (argv[i] === "--no-summary") args.noSummary = true;
    else throw new Error("unknown argument " + argv[i]);
  }
  return args;
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  await zstd.isLoaded;
  await lz4.isLoaded;
  const decompressHandlers = {
    zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
    lz4: (buffer, size) => lz4(buffer, Number(size)),
  };
  const bytes = new Uint8Array(fs.readFileSync(args.file));

  // 1. The stream reader: every record in file order, chunks decompressed and their CRCs checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const counts = { Header: 0, Footer: 0, DataEnd: 0, Message: 0 };
  let dataEnd;
  const streamSchemas = new Map(), streamChannels = new Map(), streamMessages = [];
  for (let record; (record = stream.nextRecord()); ) {
    counts[record.type] = (counts[record.type] || 0) + 1;
    if (record.type === "DataEnd") dataEnd = record;
    if (record.type === "Schema") streamSchemas.set(record.id, record);
    if (record.type === "Channel") streamChannels.set(record.id, record);
    if (record.type === "Message" && args.noSummary) streamMessages.push(record);
  }
  if (args.noSummary) return checkCut(args, counts, streamSchemas, streamChannels, streamMessages);
  check(stream.done(), "the stream reader reads the whole file, up to the trailing magic");
  check(counts.Header === 1 && counts.Footer === 1 && counts.DataEnd === 1, "one Header, one Data End, one Footer");

  // Data End: the CRC of every byte before it (the offset where the summary starts, less its 13 bytes).
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const summaryStart = Number(view.getBigUint64(bytes.length - 8 - 29 + 9, true));
  check(dataEnd.dataSectionCrc !== 0 && dataEnd.dataSectionCrc === crc32(bytes.subarray(0, summaryStart - 13)),
        "Data End holds the CRC32 of the data section");

  // 2. The indexed reader: footer, summary section (its CRC), chunk indexes, message indexes.
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  check(reader.chunkIndexes.length > 0, "the summary has chunk indexes (" + reader.chunkIndexes.length + ")");
  check(reader.statistics !== undefined, "the summary has statistics");
  const compressions = new Set(reader.chunkIndexes.map((c) => c.compression || "none"));
  console.log("  compression: " + [...compressions].join(", "));

  // 3. Every schema parses (omgidl) and gives a message reader of its root type.
  const readers = new Map();
  for (const [id, schema] of reader.schemasById) {
    check(schema.encoding === "omgidl", "schema " + schema.name + " is omgidl");
    const text = new TextDecoder().decode(schema.data);
    let definitions;
    try {
      definitions = parseIDL(text);
    } catch (e) {
      check(false, "schema " + schema.name + " parses: " + e.message + "\n" + text);
    }
    readers.set(id, new MessageReader(schema.name, definitions));
    check(true, "schema " + schema.name + " parses");
  }

  // 4. Every message of every channel decodes; the statistics count them.
  const decoded = new Map();  // topic -> [message]
  const perChannel = new Map();
  let total = 0;
  for await (const message of reader.readMessages()) {
    const channel = reader.channelsById.get(message.channelId);
    const messageReader = readers.get(channel.schemaId);
    if (!decoded.has(channel.topic)) decoded.set(channel.topic, []);
    perChannel.set(channel.id, (perChannel.get(channel.id) || 0) + 1);
    ++total;
    if (messageReader === undefined) continue;  // a channel without schema: recorded, not decodable
    let value;
    try {
      value = messageReader.readMessage(message.data);
    } catch (e) {
      check(false, channel.topic + ": message " + message.sequence + " decodes: " + e.message);
    }
    value.__logTime = message.logTime;
    value.__sequence = message.sequence;
    value.__publishTime = message.publishTime;
    decoded.get(channel.topic).push(value);
  }
  check(total === Number(reader.statistics.messageCount),
        "every message read (" + total + ") and the statistics agree");
  for (const [id, n] of reader.statistics.channelMessageCounts) {
    check((perChannel.get(id) || 0) === Number(n), reader.channelsById.get(id).topic + ": " + n + " messages decode");
  }
  let ordered = true;
  for (const [, messages] of decoded) {
    for (let i = 1; i < messages.length; ++i) ordered = ordered && messages[i].__logTime >= messages[i - 1].__logTime;
  }
  check(ordered, "log times never go back within a topic");

  expectCounts(args, decoded);
  for (const topic of args.contiguous) {
    const seqs = (decoded.get(topic) || []).map((m) => m.__sequence);
    check(seqs.length > 0 && seqs.every((s, i) => s === i + 1),
          topic + ": sequence numbers 1.." + seqs.length + ", none missing (every sample its writer sent)");
  }
  if (args.metadataCounts) {
    const records = [];
    for await (const m of reader.readMetadata({ name: args.metadataCounts })) records.push(m);
    check(records.length === 1, "one Metadata record " + args.metadataCounts);
    const md = records[0].metadata;
    for (const [id, n] of reader.statistics.channelMessageCounts) {
      const topic = reader.channelsById.get(id).topic;
      check(md.get("messages." + topic) === String(n),
            "metadata " + args.metadataCounts + ": messages." + topic + " = " + md.get("messages." + topic) +
            ", the statistics " + n);
      // lost.<topic>: the gaps in the sequence numbers, as this file's messages show them (one writer a topic)
      if (md.has("lost." + topic)) {
        const seqs = (decoded.get(topic) || []).map((m) => m.__sequence);
        let gaps = 0;
        for (let i = 1; i < seqs.length; ++i) gaps += Math.max(0, seqs[i] - seqs[i - 1] - 1);
        check(md.get("lost." + topic) === String(gaps),
              "metadata " + args.metadataCounts + ": lost." + topic + " = " + md.get("lost." + topic) +
              ", the gaps in the file's sequence numbers " + gaps);
      }
    }
  }
  for (const v of args.values) {
    const [topic, file] = v.split("=");
    const expected = fs.readFileSync(file, "utf8").split("\n").filter((l) => l.trim()).map((l) => JSON.parse(l));
    const got = (decoded.get(topic) || []).map(plain);
    check(got.length === expected.length, topic + ": " + got.length + " messages, " + expected.length + " expected");
    for (let i = 0; i < got.length; ++i) {
      if (JSON.stringify(got[i]) !== JSON.stringify(expected[i])) {
        check(false, topic + " message " + i + ": " + JSON.stringify(got[i]) + " != " + JSON.stringify(expected[i]));
      }
    }
    check(true, topic + ": every message equals the expected one, in order");
  }
  if (args.steps) checkSteps(args, decoded);
  console.log(passed + " passed, 0 failed");
}

function expectCounts(args, decoded) {
  for (const e of args.expect) {
    const [topic, count] = e.split("=");
    const n = (decoded.get(topic) || []).length;
    check(count === "+" ? n > 0 : n === Number(count), topic + ": " + n + " messages (expected " + count + ")");
  }
}

// A file cut short: what the stream reader read (schemas, channels, messages) parses and decodes.
function checkCut(args, counts, schemas, channels, messages) {
  check(counts.Header === 1, "one Header");
  check(counts.Footer === 0 && counts.DataEnd === 0, "no Data End, no Footer: the file is cut short");
  const readers = new Map();
  for (const [id, schema] of schemas) {
    readers.set(id, new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))));
  }
  check(schemas.size > 0 && channels.size > 0, schemas.size + " schemas parse, " + channels.size + " channels");
  const decoded = new Map();
  for (const message of messages) {
    const channel = channels.get(message.channelId);
    check(channel !== undefined, "message of channel " + message.channelId + " after its Channel record");
    if (!decoded.has(channel.topic)) decoded.set(channel.topic, []);
    let value;
    try {
      value = readers.get(channel.schemaId).readMessage(message.data);
    } catch (e) {
      check(false, channel.topic + ": message " + message.sequence + " decodes: " + e.message);
    }
    value.__sequence = message.sequence;
    decoded.get(channel.topic).push(value);
  }
  check(true, messages.length + " messages in the complete chunks decode");
  expectCounts(args, decoded);
  if (args.steps) checkSteps(args, decoded);
  console.log(passed + " passed, 0 failed");
}

// A decoded message as plain JSON values (typed arrays to arrays, without our timestamps).
function plain(m) {
  const out = {};
  for (const [k, v] of Object.entries(m)) {
    if (k.startsWith("__")) continue;
    out[k] = ArrayBuffer.isView(v) ? Array.from(v) : v;
  }
  return out;
}

function checkSteps(args, decoded) {
  const lines = fs.readFileSync(args.steps, "utf8").trim().split("\n");
  const header = lines[0].split(",");
  const col = (name) => {
    const i = header.indexOf(name);
    if (i < 0) throw new Error("steps.csv has no column " + name + " (" + header.join(",") + ")");
    return i;
  };
  const rows = new Map();
  for (const line of lines.slice(1)) {
    const f = line.split(",");
    rows.set(f[col("trial")] + "," + f[col("step")], f);
  }
  const trials = args.trials;
  const steps = rows.size / trials;
  check(Number.isInteger(steps) && steps > 0, "steps.csv: " + trials + " trials of " + steps + " steps");
  // Exact equality: the CSV prints each double in its shortest round-trip form, so Number(text) is that double.
  const same = (values, row, names, what) => {
    for (let i = 0; i < names.length; ++i) {
      if (values[i] !== Number(row[col(names[i])])) {
        check(false, what + ": " + names[i] + " is " + values[i] + ", steps.csv " + row[col(names[i])]);
      }
    }
  };
  // steps.csv: theta and theta_dot are the measured state x_hat (joint_state), f_true the true force.
  const x_hat = ["theta_1", "theta_2", "theta_3", "theta_dot_1", "theta_dot_2", "theta_dot_3"];
  const f = ["f_true_1", "f_true_2", "f_true_3"];
  const u = ["u_1", "u_2", "u_3"];
  const m = ["m_1", "m_2", "m_3"];
  const seen = (topic) => {
    const set = new Set();
    for (const s of decoded.get("mrlc/robot0/" + topic) || []) set.add(s.trial + "," + s.step);
    return set;
  };

  const wanted = (topic) => args.stepsTopics.includes(topic);
  let n = 0;
  if (wanted("joint_state")) {
  for (const s of decoded.get("mrlc/robot0/joint_state") || []) {
    const row = rows.get(s.trial + "," + s.step);
    if (!row) continue;  // the state at j = N, or a trial past the ones recorded in the CSV
    same([...s.position, ...s.velocity], row, x_hat, "joint_state trial " + s.trial + " step " + s.step);
    ++n;
  }
  const js = seen("joint_state");
  check([...rows.keys()].every((k) => js.has(k)), "joint_state: every step of steps.csv recorded (" + n + " equal)");
  }

  n = 0;
  if (wanted("servo_command")) {
  for (const s of decoded.get("mrlc/robot0/servo_command") || []) {
    const row = rows.get(s.trial + "," + s.step);
    if (!row) continue;
    same([...s.command, ...s.feedforward], row, [...u, ...m], "servo_command trial " + s.trial + " step " + s.step);
    ++n;
  }
  const sc = seen("servo_command");
  check([...rows.keys()].every((k) => sc.has(k)), "servo_command: every step recorded (" + n + " equal)");
  }

  n = 0;
  if (wanted("plant_trace")) {
  const covered = new Set();
  for (const c of decoded.get("mrlc/robot0/plant_trace") || []) {
    const count = c.measured.length / 6;  // true_state has no column in steps.csv (but see --true-state-measured)
    for (let i = 0; i < count; ++i) {
      const j = c.step + i;
      const row = rows.get(c.trial + "," + j);
      if (!row) continue;
      const where = "plant_trace trial " + c.trial + " step " + j;
      same(Array.from(c.measured.slice(6 * i, 6 * i + 6)), row, x_hat, where);
      if (args.trueStateMeasured) same(Array.from(c.true_state.slice(6 * i, 6 * i + 6)), row, x_hat, where + " true_state");
      same(Array.from(c.force_true.slice(3 * i, 3 * i + 3)), row, f, where);
      if (3 * i < c.command.length) {
        same(Array.from(c.command.slice(3 * i, 3 * i + 3)), row, u, where);
        same(Array.from(c.feedforward.slice(3 * i, 3 * i + 3)), row, m, where);
      }
      covered.add(c.trial + "," + j);
      ++n;
    }
  }
  check([...rows.keys()].every((k) => covered.has(k)), "plant_trace: every step of steps.csv in a chunk (" + n + " equal)" +
        (args.trueStateMeasured ? ", true_state too" : ""));
  }

  n = 0;
  if (wanted("force_trace")) {
  const covered = new Set();
  const f_hat = ["f_1", "f_2", "f_3"];
  for (const c of decoded.get("mrlc/robot0/force_trace") || []) {
    for (let i = 0; i < c.force.length / 3; ++i) {
      const j = c.step + i;
      const row = rows.get(c.trial + "," + j);
      if (!row) continue;
      same(Array.from(c.force.slice(3 * i, 3 * i + 3)), row, f_hat, "force_trace trial " + c.trial + " step " + j);
      covered.add(c.trial + "," + j);
      ++n;
    }
  }
  check([...rows.keys()].every((k) => covered.has(k)), "force_trace: every step of steps.csv in a chunk (" + n + " equal)");
  }
}

main().catch((e) => {
  console.error("FAIL: " + (e && e.stack ? e.stack : e));
  console.log(passed + " passed, 1 failed");
  process.exit(1);
});
