// Foxglove's own client of its WebSocket protocol (@foxglove/ws-protocol's FoxgloveClient over the `ws`
// package) against mrlc_topic serve, and its decoder of the advertised schemas (@foxglove/omgidl-parser,
// @foxglove/omgidl-serialization's MessageReader), as the Foxglove app uses them. CommonJS, Node 18+.
//
//   node foxglove_client.cjs check URL STOP_FILE OUT_JSON TOPIC...
//        subscribes to TOPIC (leaf names: joint_state, trial_summary) as soon as each is advertised and
//        decodes every message until STOP_FILE exists; then waits for the server's last status and writes
//        OUT_JSON: {serverInfo, channels, decoded: {topic: [messages]}, dropped (the server's count in its
//        status messages), statuses}.
//   node foxglove_client.cjs stall URL STOP_FILE OUT_JSON LEAF...
//        subscribes to every channel; once it has those of every LEAF, it stops reading its socket until
//        STOP_FILE exists; then reads all
//        that waited and writes OUT_JSON as above (decoded: counts per topic only).
//   node foxglove_client.cjs count URL TOPIC...
//        subscribes to TOPIC (leaf names) and decodes every message until SIGINT/SIGTERM, then prints
//        "received N" (tests/topic_tool/reader_overhead.sh, condition serve).
//   node foxglove_client.cjs hostile URL
//        malformed and hostile messages, each of which must get an error status (or, the 20 MB frame, the
//        connection closed); a connection without the subprotocol is refused; then a new client
//        must still get serverInfo and the channels. Prints one line per check; exit 1 at the first failure.
//   node foxglove_client.cjs compare OUT_JSON STEPS_CSV SUMMARY_CSV
//        every decoded joint_state equals its row of steps.csv, every trial_summary its row of summary.csv,
//        exactly; a row with no message is allowed only as far as the server reported drops to this client.
"use strict";

const fs = require("fs");
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

const SUBPROTOCOL = FoxgloveClient.SUPPORTED_SUBPROTOCOL;

function die(message) {
  console.error("FAIL: " + message);
  process.exit(1);
}
function ok(message) {
  console.log("ok: " + message);
}
const leaf = (topic) => topic.slice(topic.lastIndexOf("/") + 1);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function untilFile(file) {
  return new Promise((resolve) => {
    const timer = setInterval(() => {
      if (fs.existsSync(file)) {
        clearInterval(timer);
        resolve();
      }
    }, 100);
  });
}

function plain(value) {
  const out = {};
  for (const [k, v] of Object.entries(value)) out[k] = ArrayBuffer.isView(v) ? Array.from(v) : v;
  return out;
}

/// The drops the server reported to this client: its status messages say "N ... (T in all, ...".
function droppedOf(statuses) {
  let dropped = 0;
  for (const s of statuses) {
    const m = /dropped for this client .*\((\d+) in all/.exec(s.message);
    if (m) dropped = Math.max(dropped, Number(m[1]));
  }
  return dropped;
}

/// A FoxgloveClient on URL that subscribes to the channels `wanted(channel)` accepts, decoding with the
/// advertised schema.
function connect(url, wanted, onDecoded) {
  const ws = new WebSocket(url, [SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const state = { ws, client, serverInfo: null, channels: new Map(), bySubscription: new Map(), statuses: [] };
  client.on("error", (e) => die("client error: " + (e && e.message)));
  client.on("serverInfo", (info) => (state.serverInfo = info));
  client.on("status", (s) => state.statuses.push(s));
  client.on("advertise", (channels) => {
    for (const c of channels) {
      state.channels.set(c.id, c);
      if (!wanted(c)) continue;
      if (c.encoding !== "cdr" || c.schemaEncoding !== "omgidl") die(c.topic + ": advertised as " + c.encoding);
      const reader = new MessageReader(c.schemaName, parseIDL(c.schema));
      state.bySubscription.set(client.subscribe(c.id), { channel: c, reader });
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const s = state.bySubscription.get(subscriptionId);
    if (!s) die("a message for subscription " + subscriptionId + ", which this client does not have");
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    let value;
    try {
      value = s.reader.readMessage(bytes);
    } catch (e) {
      die(s.channel.topic + ": a message does not decode: " + e.message);
    }
    onDecoded(s.channel, plain(value), timestamp, bytes.length);
  });
  state.opened = new Promise((resolve) => client.on("open", resolve));
  state.closed = new Promise((resolve) => client.on("close", resolve));
  return state;
}

function summary(state, decoded) {
  return {
    serverInfo: state.serverInfo,
    channels: [...state.channels.values()],
    subscribed: [...state.bySubscription.values()].map((s) => s.channel.topic),
    decoded,
    statuses: state.statuses,
    dropped: droppedOf(state.statuses),
  };
}

async function check(url, stopFile, out, leaves) {
  const decoded = {};
  const state = connect(
    url,
    (c) => leaves.includes(leaf(c.topic)),
    (channel, value) => (decoded[leaf(channel.topic)] ||= []).push(value),
  );
  await state.opened;
  await untilFile(stopFile);
  await sleep(1500);  // what is in flight, and the server's next drop report (period 0.5 s in the test)
  fs.writeFileSync(out, JSON.stringify(summary(state, decoded)));
  state.client.close();
}

async function stall(url, stopFile, out, leaves) {
  const counts = {};
  const state = connect(
    url,
    () => true,
    (channel) => (counts[leaf(channel.topic)] = (counts[leaf(channel.topic)] || 0) + 1),
  );
  await state.opened;
  // Once subscribed to every channel of LEAVES, it stops reading: the server's send buffer for it fills,
  // and TCP's windows; the server must drop for it, not wait.
  const subscribed = () => new Set([...state.bySubscription.values()].map((s) => leaf(s.channel.topic)));
  while (!leaves.every((l) => subscribed().has(l))) await sleep(20);
  // ws resumes its socket itself when its parser drains: that resume is held off until the stop file.
  const socket = state.ws._socket;
  const resume = socket.resume;
  socket.resume = () => socket;
  socket.pause();
  fs.writeFileSync(out + ".paused", "");
  await untilFile(stopFile);
  const whileStalled = Object.values(counts).reduce((a, b) => a + b, 0);
  socket.resume = resume;
  socket.resume();
  await sleep(3000);  // all that waited, and the server's drop reports after it
  fs.writeFileSync(out, JSON.stringify({ ...summary(state, counts), whileStalled }));
  state.client.close();
}

/// The next message on a raw `ws` connection that satisfies `test`, or a failure after 5 s.
function next(ws, test, what) {
  return new Promise((resolve) => {
    const timer = setTimeout(() => die("no answer within 5 s: " + what), 5000);
    const onMessage = (data, isBinary) => {
      if (isBinary) return;
      const m = JSON.parse(data.toString());
      if (!test(m)) return;
      clearTimeout(timer);
      ws.off("message", onMessage);
      resolve(m);
    };
    ws.on("message", onMessage);
  });
}

async function openRaw(url) {
  const ws = new WebSocket(url, [SUBPROTOCOL], { maxPayload: 64 << 20 });
  const info = next(ws, (m) => m.op === "serverInfo", "serverInfo");
  const channels = next(ws, (m) => m.op === "advertise", "advertise");
  await new Promise((resolve, reject) => {
    ws.once("open", resolve);
    ws.once("error", reject);
  });
  return { ws, info: await info, channels: (await channels).channels };
}

async function hostile(url) {
  const { ws, info, channels } = await openRaw(url);
  if (info.capabilities.includes("clientPublish")) die("the server offers clientPublish");
  ok("serverInfo: capabilities [" + info.capabilities + "], no clientPublish");
  const js = channels.find((c) => leaf(c.topic) === "joint_state");
  const other = channels.find((c) => c !== js);
  if (!js || !other) die("joint_state and another channel are not advertised");

  const expectError = async (send, part, what) => {
    const answer = next(ws, (m) => m.op === "status" && m.level === 2 && m.message.includes(part), what);
    send();
    const m = await answer;
    ok(what + ": error status '" + m.message.slice(0, 80) + "'");
  };
  await expectError(() => ws.send("{\"op\": subscribe"), "not JSON", "bad JSON");
  await expectError(() => ws.send(JSON.stringify({ op: "takeControl" })), "unknown op", "unknown op");
  await expectError(
    () => ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 424242 }] })),
    "no such channel", "subscription to an unknown channel");
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: js.id }] }));
  await expectError(
    () => ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: other.id }] })),
    "already in use", "a duplicate subscription id");
  await expectError(
    () => ws.send(JSON.stringify({
      op: "advertise",
      channels: [{ id: 1, topic: js.topic, encoding: "cdr", schemaName: js.schemaName }],
    })), "read-only", "client advertise");
  const publish = Buffer.alloc(5 + 64);
  publish[0] = 1;
  await expectError(() => ws.send(publish), "read-only", "client publish (binary message data)");
  await expectError(() => ws.send(JSON.stringify({ op: "setParameters", parameters: [] })), "no such capability",
                    "setParameters");

  // The server closes with 1009 (message too big: its log says so); the client mostly sees 1006, as the
  // server's socket closes with the rest of the frame unread, which resets the connection.
  ws.on("error", () => {});
  const closed = new Promise((resolve) => ws.once("close", (code) => resolve(code)));
  ws.send(Buffer.alloc(20 * 1024 * 1024, 0x41));
  const code = await Promise.race([closed, sleep(10000).then(() => "none")]);
  if (code === "none") die("a 20 MB frame: the connection is still open after 10 s");
  ok("a 20 MB frame: connection closed (client sees " + code + ")");

  const refused = await new Promise((resolve) => {
    const bare = new WebSocket(url);
    bare.once("open", () => resolve("opened"));
    bare.once("unexpected-response", (req, res) => resolve(res.statusCode));
    bare.once("error", (e) => resolve("error " + e.message));
  });
  if (refused === "opened") die("a client without the subprotocol " + SUBPROTOCOL + " was accepted");
  ok("a client without the subprotocol: refused (" + refused + ")");

  const again = await openRaw(url);
  if (!again.channels.some((c) => c.id === js.id)) die("a new client does not get the channels");
  ok("then a new client gets serverInfo and " + again.channels.length + " channels");
  again.ws.close();
}

function csv(file) {
  const lines = fs.readFileSync(file, "utf8").trim().split("\n");
  const header = lines[0].split(",");
  return { header, rows: lines.slice(1).map((l) => l.split(",")) };
}

function compare(outFile, stepsFile, summaryFile) {
  const out = JSON.parse(fs.readFileSync(outFile, "utf8"));
  const steps = csv(stepsFile);
  const summary = csv(summaryFile);
  const col = (table, name) => {
    const i = table.header.indexOf(name);
    if (i < 0) die(name + ": no such column");
    return i;
  };
  // Exact: each CSV double is written in its shortest round-trip form, Number(text) is that double.
  const same = (value, row, table, name, what) => {
    if (value !== Number(row[col(table, name)])) die(what + ": " + name + " is " + value + ", the CSV " + row[col(table, name)]);
  };
  const js = out.decoded.joint_state || [];
  const stepRows = new Map(steps.rows.map((r) => [r[0] + "," + r[1], r]));
  const seen = new Set();
  let equal = 0;
  for (const s of js) {
    const row = stepRows.get(s.trial + "," + s.step);
    if (!row) continue;  // x(N), the state after the last input: not a row of steps.csv
    for (let i = 0; i < 3; ++i) {
      same(s.position[i], row, steps, "theta_" + (i + 1), "joint_state trial " + s.trial + " step " + s.step);
      same(s.velocity[i], row, steps, "theta_dot_" + (i + 1), "joint_state trial " + s.trial + " step " + s.step);
    }
    seen.add(s.trial + "," + s.step);
    ++equal;
  }
  const ts = out.decoded.trial_summary || [];
  const summaryRows = new Map(summary.rows.map((r) => [r[0], r]));
  const summaryFields = [["f_max", "f_max"], ["contact_first_step", "contact_first_step"],
                         ["contact_last_step", "contact_last_step"], ["p_bar", "p_bar"],
                         ["deadline_misses", "deadline_misses"]];
  for (const s of ts) {
    const row = summaryRows.get(String(s.trial));
    if (!row) die("trial_summary of trial " + s.trial + ": no row in summary.csv");
    const what = "trial_summary trial " + s.trial;
    for (let i = 0; i < 3; ++i) {
      same(s.w_inf[i], row, summary, "w_inf_" + (i + 1), what);
      same(s.e_inf[i], row, summary, "e_inf_" + (i + 1), what);
      same(s.w_true_inf[i], row, summary, "w_true_inf_" + (i + 1), what);
    }
    for (const [field, name] of summaryFields) same(s[field], row, summary, name, what);
  }
  const missingSteps = steps.rows.length - seen.size;
  const missingSummaries = summary.rows.length - new Set(ts.map((s) => s.trial)).size;
  ok(equal + " joint_state messages equal steps.csv, " + ts.length + " trial_summary equal summary.csv; rows " +
     "without a message: " + missingSteps + " + " + missingSummaries + ", drops the server reported: " + out.dropped);
  if (missingSteps + missingSummaries > out.dropped) {
    die((missingSteps + missingSummaries) + " rows had no message, more than the " + out.dropped +
        " drops the server reported");
  }
  if (equal === 0 || ts.length === 0) die("nothing to compare");
}

async function count(url, leaves) {
  let n = 0;
  const state = connect(url, (c) => leaves.includes(leaf(c.topic)), () => ++n);
  await state.opened;
  console.log("connected");
  await new Promise((resolve) => {
    process.once("SIGINT", resolve);
    process.once("SIGTERM", resolve);
  });
  console.log("received " + n + " dropped " + droppedOf(state.statuses));
}

const [mode, ...args] = process.argv.slice(2);
const run = {
  check: () => check(args[0], args[1], args[2], args.slice(3)),
  stall: () => stall(args[0], args[1], args[2], args.slice(3)),
  hostile: () => hostile(args[0]),
  count: () => count(args[0], args.slice(1)),
  compare: () => compare(args[0], args[1], args[2]),
}[mode];
if (!run) die("usage: foxglove_client.cjs check|stall|count|hostile|compare ...");
Promise.resolve(run()).then(
  () => process.exit(0),
  (e) => die(e && e.stack ? e.stack : String(e)),
);
