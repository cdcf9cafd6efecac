// Prints the messages of one topic of an MCAP recording, decoded by Foxglove's omgidl decoder, as JSON lines
// (arrays plain): what `mrlc_topic echo --json` of the same samples prints, value for value.
//   node dump_topic.cjs FILE.mcap TOPIC
"use strict";
const fs = require("fs");
const { McapIndexedReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");

async function main() {
  const [file, topic] = process.argv.slice(2);
  await zstd.isLoaded;
  await lz4.isLoaded;
  const bytes = new Uint8Array(fs.readFileSync(file));
  const reader = await McapIndexedReader.Initialize({
    readable: { size: async () => BigInt(bytes.length),
                read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)) },
    decompressHandlers: { zstd: (b, n) => zstd.decompress(b, Number(n)), lz4: (b, n) => lz4(b, Number(n)) },
  });
  const readers = new Map();
  const out = [];
  for await (const m of reader.readMessages({ topics: [topic] })) {
    const channel = reader.channelsById.get(m.channelId);
    if (!readers.has(channel.schemaId)) {
      const schema = reader.schemasById.get(channel.schemaId);
      readers.set(channel.schemaId, new MessageReader(schema.name, parseIDL(new TextDecoder().decode(schema.data))));
    }
    const value = readers.get(channel.schemaId).readMessage(m.data);
    const plain = {};
    for (const [k, v] of Object.entries(value)) plain[k] = ArrayBuffer.isView(v) ? Array.from(v) : v;
    out.push(JSON.stringify(plain));
  }
  process.stdout.write(out.join("\n") + "\n");
}
main().catch((e) => { console.error(e); process.exit(1); });
