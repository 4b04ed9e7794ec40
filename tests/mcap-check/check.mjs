// Independent check of a vpsc-bag recording (a ctest, see tests/CMakeLists.txt):
//   node check.mjs FILE.mcap VPSC_BAG_BINARY [PROJECT_IDL]
// 0. With PROJECT_IDL (idl/vpsc_msgs.idl): Foxglove's OMG IDL parser (@foxglove/omgidl-parser, what Foxglove
//    uses for `omgidl` schemas) parses the whole file and makes a message reader for every struct in it, so the
//    IDL stays inside the subset Foxglove reads.
// 1. The reference TypeScript MCAP reader (@mcap/core) reads the file twice: as a stream with every CRC
//    checked, and through its summary and indexes (McapIndexedReader); both see the same messages, and as many
//    as the file's Statistics record says.
// 2. Every topic's first message is decoded by @foxglove/omgidl-serialization using only the schema stored in
//    the file, and every field agrees with what `vpsc-bag export` decodes for the same message.
// Exit 0 and a last line "mcap-check: OK" on success; exit 1 with the reason otherwise.
import { readFileSync } from "node:fs";
import { execFileSync } from "node:child_process";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

const [file, bagBinary, projectIdl] = process.argv.slice(2);
if (!file || !bagBinary) {
  console.error("usage: node check.mjs FILE.mcap VPSC_BAG_BINARY [PROJECT_IDL]");
  process.exit(2);
}
const fail = (msg) => {
  console.error(`mcap-check: FAILED: ${msg}`);
  process.exit(1);
};

// 0. The project's IDL in Foxglove's parser.
if (projectIdl) {
  let structs;
  try {
    const definitions = parseIDL(readFileSync(projectIdl, "utf8"));
    structs = definitions.filter((d) => d.aggregatedKind === "struct");
    for (const s of structs) new MessageReader(s.name, definitions);
  } catch (e) {
    // (The parser's message goes on to list every token it expected: its first lines say where and what.)
    fail(`${projectIdl}: Foxglove's OMG IDL parser refuses it: ${e.message.split("\n").slice(0, 6).join("\n")}`);
  }
  if (!structs.length) fail(`${projectIdl}: Foxglove's parser found no struct`);
  console.log(`${projectIdl}: Foxglove's OMG IDL parser reads all ${structs.length} structs`);
}
const bytes = readFileSync(file);

// 1a. Stream reader, CRCs validated.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
let streamMessages = 0;
let sawFooter = false;
for (let rec; (rec = stream.nextRecord()); ) {
  if (rec.type === "Message") streamMessages++;
  if (rec.type === "Footer") sawFooter = true;
}
if (!stream.done()) fail(`the stream reader did not reach the end (${stream.bytesRemaining()} bytes left)`);
if (!sawFooter) fail("no Footer record");

// 1b. Indexed reader: summary, chunk indexes, message indexes.
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
};
const reader = await McapIndexedReader.Initialize({ readable });
if (!reader.statistics) fail("no Statistics record in the summary");
const firstByChannel = new Map();
let indexedMessages = 0;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  indexedMessages++;
  if (!firstByChannel.has(m.channelId)) firstByChannel.set(m.channelId, m);
}
const statCount = Number(reader.statistics.messageCount);
if (streamMessages !== indexedMessages || indexedMessages !== statCount) {
  fail(`message counts differ: stream ${streamMessages}, indexed ${indexedMessages}, Statistics ${statCount}`);
}
console.log(`read ${indexedMessages} messages on ${reader.channelsById.size} channels (stream, indexed and Statistics agree)`);

// 2. Decode with the stored schema only, and compare with vpsc-bag's own decoder.
const flatten = (value, path, out) => {
  if (value === null || value === undefined) return out;
  if (typeof value === "bigint" || typeof value === "number" || typeof value === "boolean" || typeof value === "string") {
    out.set(path, value);
  } else if (ArrayBuffer.isView(value) || Array.isArray(value)) {
    Array.from(value).forEach((v, i) => flatten(v, `${path}[${i}]`, out));
  } else {
    for (const [k, v] of Object.entries(value)) flatten(v, path ? `${path}.${k}` : k, out);
  }
  return out;
};
const csvRows = (text) => {
  const rows = [];
  let row = [], cell = "", quoted = false;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { cell += '"'; i++; }
      else if (c === '"') quoted = false;
      else cell += c;
    } else if (c === '"') quoted = true;
    else if (c === ",") { row.push(cell); cell = ""; }
    else if (c === "\n") { row.push(cell); rows.push(row); row = []; cell = ""; }
    else cell += c;
  }
  return rows;
};
let decodedTopics = 0;
for (const [channelId, channel] of reader.channelsById) {
  const first = firstByChannel.get(channelId);
  if (!first) continue;
  const schema = reader.schemasById.get(channel.schemaId);
  if (!schema) fail(`channel '${channel.topic}' has no schema`);
  if (schema.encoding !== "omgidl" || channel.messageEncoding !== "cdr") {
    fail(`channel '${channel.topic}': schema encoding '${schema.encoding}', message encoding '${channel.messageEncoding}'`);
  }
  const definitions = parseIDL(new TextDecoder().decode(schema.data));
  const enumValues = new Set();
  const collect = (defs) => defs.forEach((d) => {
    if (d.isConstant) enumValues.add(`${d.name}=${d.value}`);
    if (d.definitions) collect(d.definitions);
  });
  collect(definitions);
  const decoded = flatten(new MessageReader(schema.name, definitions).readMessage(first.data), "", new Map());
  const rows = csvRows(execFileSync(bagBinary, ["export", file, "--topic", channel.topic, "--csv"], { encoding: "utf8", maxBuffer: 1 << 28 }));
  const [header, row] = rows;
  if (!row) fail(`vpsc-bag export gave no rows for '${channel.topic}'`);
  if (row[0] !== first.logTime.toString()) fail(`'${channel.topic}': first message log time ${first.logTime}, vpsc-bag's ${row[0]}`);
  const ours = new Map(header.map((h, i) => [h, row[i]]));
  ours.delete("log_time_ns");
  ours.delete("publish_time_ns");
  for (const [path, ref] of decoded) {
    if (!ours.has(path)) fail(`'${channel.topic}': field '${path}' decoded by the reference reader, not by vpsc-bag`);
    const mine = ours.get(path);
    ours.delete(path);
    let same;
    if (typeof ref === "number" && mine !== "" && isNaN(Number(mine))) same = enumValues.has(`${mine}=${ref}`);
    else if (typeof ref === "number") same = Math.abs(ref - Number(mine)) <= 1e-12 * Math.max(1, Math.abs(ref));
    else if (typeof ref === "boolean") same = (ref ? "1" : "0") === mine;
    else same = ref.toString() === mine;
    if (!same) fail(`'${channel.topic}': field '${path}': reference reader ${ref}, vpsc-bag ${mine}`);
  }
  const extra = [...ours.entries()].filter(([, v]) => v !== "");
  if (extra.length) fail(`'${channel.topic}': vpsc-bag decoded fields the reference reader did not: ${extra.map(([k]) => k).join(", ")}`);
  console.log(`${channel.topic} (${schema.name}): ${decoded.size} fields of the first message agree`);
  decodedTopics++;
}
if (decodedTopics === 0) fail("no topic had a message");
console.log(`mcap-check: OK (${decodedTopics} topics decoded with the stored schemas)`);
