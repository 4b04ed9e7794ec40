// A recording with the derived Foxglove channels as Foxglove reads it (tests/integration/foxglove_recording.sh
// makes them with `vpsc-bag export --foxglove` and `vpsc-bag record --foxglove`, then this):
//   node recording_check.mjs --mcap FILE.mcap --pair PAIR.yaml --scene SCENE.yaml --kin VPSC_KIN
//                            [--source-mcap IN.mcap] [--expect-camera]
// 1. The reference TypeScript reader (@mcap/core) reads the file as a stream (every CRC checked) and through
//    its indexes, both agreeing with the Statistics record.
// 2. Every derived channel is there (encoding cdr, schema encoding omgidl, the schema name expected) and
//    every message of every channel decodes with the schema stored in the file alone
//    (@foxglove/omgidl-serialization); the latched initial messages (the scene, the frustum, the calibration,
//    /robot_description) come before the first joint state.
// 3. The content, as live: every joint state's transforms (same stamp) compose to `vpsc-kin links` (1e-9), the
//    EE goal frame is the goal's pose, the scene's entities are the scene file's objects, /robot_description is
//    the combined URDF of both arms; with camera images (or --expect-camera) the JPEGs decode to the images'
//    size and the calibration matches the pair; with component status a foxglove::Log for each component; the
//    "vpsc" metadata names the pair and scene.
// 4. With --source-mcap (an export's input): every channel and message of it is in the file unchanged
//    (same topic, schema, log time and bytes, in order).
// Exit 0 with a last line "foxglove-recording: OK ..." when every check passed.
import { readFileSync, writeFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import * as L from "./lib.mjs";

L.setPrefix("foxglove-recording");
const usage = "usage: node recording_check.mjs --mcap FILE --pair FILE --scene FILE --kin VPSC_KIN [--source-mcap IN] [--expect-camera] [--save-image FILE]";
const args = L.parseArgs(process.argv.slice(2), {
  mcap: { required: true }, pair: { required: true }, scene: { required: true }, kin: { required: true },
  "source-mcap": {}, "expect-camera": { flag: true }, "save-image": {},
}, usage);

async function openMcap(file) {
  const bytes = readFileSync(file);
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  let streamMessages = 0;
  for (let rec; (rec = stream.nextRecord()); ) if (rec.type === "Message") streamMessages++;
  if (!stream.done()) L.fail(`${file}: the stream reader did not reach the end (${stream.bytesRemaining()} bytes left)`);
  const readable = { size: async () => BigInt(bytes.length), read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)) };
  const reader = await McapIndexedReader.Initialize({ readable });
  if (!reader.statistics) L.fail(`${file}: no Statistics record`);
  const messages = [];
  for await (const m of reader.readMessages({ validateCrcs: true })) messages.push(m);
  const stat = Number(reader.statistics.messageCount);
  if (messages.length !== streamMessages || messages.length !== stat) L.fail(`${file}: message counts differ: stream ${streamMessages}, indexed ${messages.length}, Statistics ${stat}`);
  return { reader, messages };
}

async function main() {
  const { reader, messages } = await openMcap(args.mcap);
  L.say(`${args.mcap}: ${messages.length} messages on ${reader.channelsById.size} channels, read as a stream (CRCs checked) and through the indexes, agreeing with the Statistics record`);
  const pair = L.readPair(args.pair);

  // ---- 2. channels and decoding ----
  const byTopic = new Map();
  for (const c of reader.channelsById.values()) {
    if (byTopic.has(c.topic)) L.fail(`topic '${c.topic}' on two channels`);
    const schema = reader.schemasById.get(c.schemaId);
    if (!schema) L.fail(`channel '${c.topic}' has no schema`);
    if (c.messageEncoding !== "cdr" || schema.encoding !== "omgidl") L.fail(`channel '${c.topic}': message encoding '${c.messageEncoding}', schema encoding '${schema.encoding}' (expected cdr, omgidl)`);
    byTopic.set(c.topic, { channel: c, schema, reader: L.messageReader(schema.name, new TextDecoder().decode(schema.data)), decoded: [] });
  }
  for (const d of L.DERIVED_CHANNELS) {
    const t = byTopic.get(d.topic);
    if (!t) L.fail(`no channel '${d.topic}' (channels: ${[...byTopic.keys()].join(", ")})`);
    if (t.schema.name !== d.schemaName) L.fail(`'${d.topic}': schema '${t.schema.name}', expected '${d.schemaName}'`);
  }
  const topicOf = (m) => reader.channelsById.get(m.channelId).topic;
  const events = [];
  const bulky = new Set(["vpsc/camera/image", "vpsc/foxglove/camera/image"]);  // keep a few, decode all
  for (const m of messages) {
    const t = byTopic.get(topicOf(m));
    let message;
    try {
      message = t.reader.readMessage(m.data);
    } catch (e) {
      L.fail(`'${t.channel.topic}' (${t.schema.name}): the message at log time ${m.logTime} does not decode with the stored schema: ${e.message}`);
    }
    t.count = (t.count ?? 0) + 1;
    if (!bulky.has(t.channel.topic) || t.decoded.length < 5) t.decoded.push({ logTime: m.logTime, message });
    const kind = { "vpsc/joint_states": "joint_state", "vpsc/foxglove/transforms": "transforms", "vpsc/ee_goal": "ee_goal" }[t.channel.topic];
    if (kind) events.push({ kind, message });
  }
  const counts = [...byTopic.entries()].map(([topic, t]) => `${topic} ${t.count ?? 0}`);
  L.say(`every message of every channel decodes with the schema stored in the file (${counts.join(", ")})`);
  const got = (topic) => byTopic.get(topic)?.decoded ?? [];
  const joints = got("vpsc/joint_states");
  if (!joints.length) L.fail("no vpsc/joint_states in the recording");
  for (const topic of ["vpsc/foxglove/scene", "vpsc/foxglove/camera_frustum", "vpsc/foxglove/camera/calibration", "/robot_description"]) {
    const first = got(topic)[0];
    if (!first) L.fail(`no message on the latched channel '${topic}'`);
    if (first.logTime > joints[0].logTime) L.fail(`'${topic}': its first message (log time ${first.logTime}) comes after the first joint state (${joints[0].logTime})`);
  }
  for (const topic of ["vpsc/foxglove/transforms", "vpsc/foxglove/arms", "vpsc/foxglove/visibility"]) {
    if (!got(topic).length) L.fail(`no message on '${topic}' (derived from the joint states)`);
  }
  if (got("vpsc/viewpoint_goal").length && !got("vpsc/foxglove/viewpoint").length) L.fail("viewpoint goals recorded but no 'vpsc/foxglove/viewpoint' message");
  L.say("the latched channels (scene, frustum, calibration, /robot_description) start before the first joint state; transforms, arms, visibility and viewpoint are there");

  // ---- 3. content ----
  const fk = L.checkTransformsAgainstFk({ events, kinBinary: args.kin, pairFile: args.pair, requireAll: true, minPerArm: 50 });
  L.say(`transforms: all ${fk.checked.manipulator} manipulator and ${fk.checked.camera_arm} camera-arm joint states have their transforms; ${fk.frames} frames composed from 'world' equal vpsc-kin links within 1e-9 (largest differences ${fk.maxDp.toExponential(1)} m, ${fk.maxDr.toExponential(1)})`);
  const ee = L.checkEeGoalTransforms(events);
  const goals = got("vpsc/ee_goal").length;
  if (goals && ee.matched !== goals) L.fail(`${goals} EE goals recorded, ${ee.matched} world -> ee_goal transforms with their stamps and poses`);
  L.say(`ee_goal: ${ee.matched} world -> ee_goal transforms, one per recorded goal, at its pose`);
  const scenes = got("vpsc/foxglove/scene");
  L.say(`scene: ${L.checkScene(scenes[scenes.length - 1].message, args.scene)} entities are the objects of ${args.scene}`);
  const descriptions = got("/robot_description");
  const urdf = L.checkCombinedUrdf(descriptions[descriptions.length - 1].message.data, pair, "/robot_description");
  L.say(`/robot_description: a well-formed URDF, ${urdf.links} links (world and every link of both arms, prefixed), ${urdf.joints} joints, a tree under 'world'`);

  const raw = got("vpsc/camera/image"), jpegs = got("vpsc/foxglove/camera/image");
  const rawCount = byTopic.get("vpsc/camera/image")?.count ?? 0;
  if (args["expect-camera"] && !jpegs.length) L.fail("--expect-camera: no message on 'vpsc/foxglove/camera/image'");
  if (jpegs.length) {
    // The raw images may be left out of a recording (too big): then the calibration says the size.
    const cals = got("vpsc/foxglove/camera/calibration");
    const cal = cals[cals.length - 1].message;
    const size = raw.length ? { width: raw[0].message.width, height: raw[0].message.height } : { width: cal.width, height: cal.height };
    jpegs.forEach((j, i) => L.checkJpeg(j.message, size.width, size.height, `JPEG ${i}`));
    const f = L.checkCalibration(cal, pair, size.width, size.height, "camera calibration");
    L.say(`camera: ${jpegs.length} JPEGs checked decode (jpeg-js) to ${size.width}x${size.height} (${raw.length ? "the raw images' size" : "the calibration's size; raw images not recorded"}), calibration f = ${f.toFixed(3)} px from the pair`);
    if (args["save-image"]) { writeFileSync(args["save-image"], jpegs[jpegs.length - 1].message.data); L.say(`saved a camera frame to ${args["save-image"]}`); }
  } else if (rawCount) {
    L.fail(`${rawCount} camera images recorded but no 'vpsc/foxglove/camera/image' message`);
  }
  const statuses = got("vpsc/component_status").map((s) => s.message);
  const logCount = L.checkLogs(statuses, got("vpsc/foxglove/log").map((s) => s.message), true, "log");
  if (statuses.length) L.say(`log: ${logCount} foxglove::Log messages, each a recorded vpsc/component_status (level, message, stamp) and a change, one at least from each of the ${new Set(statuses.map((s) => s.component_name ?? s.component)).size} components`);

  const meta = [];
  for await (const m of reader.readMetadata({ name: "vpsc" })) meta.push(m);
  if (!meta.length) L.fail(`no "vpsc" metadata record (the pair and scene the derived channels were made with)`);
  const md = meta[meta.length - 1].metadata;
  const keys = [...md.keys()];
  if (!keys.some((k) => k.startsWith("pair")) || !keys.some((k) => k.startsWith("scene"))) L.fail(`the "vpsc" metadata has keys ${keys.join(", ")}: no pair/scene`);
  L.say(`metadata "vpsc": ${keys.map((k) => `${k}=${md.get(k)}`).join(", ")}`);

  // ---- 4. the export's input, unchanged ----
  if (args["source-mcap"]) {
    const src = await openMcap(args["source-mcap"]);
    const perTopic = (msgs, r) => {
      const out = new Map();
      for (const m of msgs) {
        const t = r.channelsById.get(m.channelId).topic;
        if (!out.has(t)) out.set(t, []);
        out.get(t).push(m);
      }
      return out;
    };
    const a = perTopic(src.messages, src.reader), b = perTopic(messages, reader);
    for (const c of src.reader.channelsById.values()) {
      const mine = [...reader.channelsById.values()].find((x) => x.topic === c.topic);
      if (!mine) L.fail(`'${c.topic}' of ${args["source-mcap"]} is not in the export`);
      const s1 = src.reader.schemasById.get(c.schemaId), s2 = reader.schemasById.get(mine.schemaId);
      if (s1.name !== s2.name || Buffer.compare(Buffer.from(s1.data), Buffer.from(s2.data)) !== 0) L.fail(`'${c.topic}': its schema changed in the export`);
      const x = a.get(c.topic) ?? [], y = b.get(c.topic) ?? [];
      if (x.length !== y.length) L.fail(`'${c.topic}': ${x.length} messages in the source, ${y.length} in the export`);
      x.forEach((m, i) => {
        if (m.logTime !== y[i].logTime || Buffer.compare(Buffer.from(m.data), Buffer.from(y[i].data)) !== 0) L.fail(`'${c.topic}': message ${i} (log time ${m.logTime}) differs in the export`);
      });
    }
    L.say(`every channel and message of ${args["source-mcap"]} (${src.messages.length}) is in the export unchanged`);
  }
  L.say("OK (every channel decoded with its stored schema; transforms, scene, URDF" + (jpegs.length ? ", camera" : "") + " checked)");
}

L.runMain(main);
