// The running vpsc-foxglove-bridge as Foxglove's clients see it (tests/integration/foxglove_live.sh starts the
// graph and the bridge, then this):
//   node live_check.mjs --url ws://127.0.0.1:PORT --pair PAIR.yaml --scene SCENE.yaml --kin VPSC_KIN
//                       --topics-hpp components/runtime/topics.hpp --bridge-params foxglove-bridge.yaml
//                       [--save-image FILE.jpg] [--timeout-s 90]
// 1. Handshakes: foxglove.sdk.v1 and foxglove.websocket.v1 are each accepted with that subprotocol selected,
//    a list with an unknown one first gets the known one, an unknown subprotocol alone or none is refused
//    with HTTP 400.
// 2. One client per subprotocol: serverInfo's fields, every graph topic of the C++ topic table and every
//    derived channel advertised once, encoding cdr, schemaEncoding omgidl, the schema name expected, a schema
//    Foxglove's parser reads; time frames.
// 3. Subscribed to everything, every message of every channel decoded with the advertised schema alone; the
//    content: the transforms compose to `vpsc-kin links` of the joint states with the same stamp (1e-9), the
//    EE goal frame is the goal's pose, the scene's entities are the scene file's objects, the JPEG decodes
//    to the raw image's size (and the calibration says that size, with the pair's intrinsics), each log is
//    a vpsc/component_status seen (level, message, stamp) and each a change, the /robot_description channel
//    and the getParameters answer are the combined URDF of both arms, each arm's own parameter its URDF prefixed,
//    subscribeParameterUpdates answers with the current value.
// 4. Bad requests (garbage, a JSON array, an unknown op, an unknown channel, a duplicate subscription id, a
//    client advertise, a binary frame) each get a status error, the client staying connected and served; a
//    frame over the bridge's max_client_frame_kib, and one 17 times that, each get a status error too or
//    (as the issue allows) the connection dropped (1009, message too big; or 1006 when a reset swallowed that
//    close frame); the bridge serves a new client afterwards.
// 5. 8 clients at once, each with its own subscriptions: each receives exactly its channels, under its own
//    subscription ids; an unsubscribe stops that channel for that client only.
// Exit 0 with a last line "foxglove-live: OK ..." when every check passed; 1 naming the first that failed.
import { writeFileSync, readFileSync } from "node:fs";
import YAML from "yaml";
import * as L from "./lib.mjs";

L.setPrefix("foxglove-live");
const usage = "usage: node live_check.mjs --url ws://HOST:PORT --pair FILE --scene FILE --kin VPSC_KIN --topics-hpp FILE --bridge-params FILE [--save-image FILE] [--timeout-s S]";
const args = L.parseArgs(process.argv.slice(2), {
  url: { required: true }, pair: { required: true }, scene: { required: true }, kin: { required: true },
  "topics-hpp": { required: true }, "bridge-params": { required: true }, "save-image": {},
  "timeout-s": { number: true, default: 90 },
}, usage);
const timeoutMs = args["timeout-s"] * 1000;
const SDK = "foxglove.sdk.v1", WEBSOCKET = "foxglove.websocket.v1";
const clients = [];
const open = (subprotocols, name) => { const c = new L.TestClient(args.url, subprotocols, name); clients.push(c); return c; };

// Topics the graph of foxglove_live.sh publishes (robot-sim, safety-gate, solver, arbiter, visibility with
// ray casting, input-mapper, camera-sim, operator-sim): each must reach the client. The others (lockstep,
// safety_reset, marker_detection, the nudge and exploration before the scenario presses them) are checked
// when they carry messages.
const MUST_CARRY = ["vpsc/operator_input", "vpsc/ee_goal", "vpsc/visibility", "vpsc/viewpoint_goal", "vpsc/mode",
  "vpsc/joint_states", "vpsc/joint_commands", "vpsc/camera_pose", "vpsc/solver_status", "vpsc/component_status",
  "vpsc/steps", "vpsc/camera/image", "vpsc/safe_joint_commands", "vpsc/safety_status"];

async function checkHandshakes() {
  for (const [offered, expect] of [[[SDK], SDK], [[WEBSOCKET], WEBSOCKET], [["x.unknown.v1", WEBSOCKET], WEBSOCKET], [[WEBSOCKET, SDK], WEBSOCKET]]) {
    const r = await L.handshake(args.url, offered);
    if (!r.accepted) L.fail(`offering [${offered.join(", ")}]: not accepted (${JSON.stringify(r)})`);
    if (r.protocol !== expect) L.fail(`offering [${offered.join(", ")}]: the server selected '${r.protocol}', expected '${expect}'`);
  }
  for (const offered of [["foxglove.websocket.v2"], []]) {
    const r = await L.handshake(args.url, offered);
    if (r.refused !== 400) L.fail(`offering [${offered.join(", ")}]: expected HTTP 400, got ${JSON.stringify(r)}`);
  }
  L.say(`handshakes: ${SDK} and ${WEBSOCKET} accepted (the offered one selected, an unknown one skipped); 'foxglove.websocket.v2' alone and no subprotocol refused with HTTP 400`);
}

function checkServerInfoAndChannels(client, expected) {
  const info = client.serverInfo;
  if (typeof info.name !== "string" || !info.name) L.fail(`${client.name}: serverInfo.name ${JSON.stringify(info.name)}`);
  if (!Array.isArray(info.capabilities)) L.fail(`${client.name}: serverInfo.capabilities is not a list`);
  for (const c of ["time", "parameters"]) if (!info.capabilities.includes(c)) L.fail(`${client.name}: serverInfo.capabilities ${JSON.stringify(info.capabilities)} lacks '${c}'`);
  if (info.capabilities.includes("clientPublish")) L.fail(`${client.name}: a read-only bridge declares 'clientPublish'`);
  if (!Array.isArray(info.supportedEncodings)) L.fail(`${client.name}: serverInfo.supportedEncodings is not a list`);
  if (typeof info.metadata !== "object" || info.metadata === null || Array.isArray(info.metadata)) L.fail(`${client.name}: serverInfo.metadata is not an object`);
  if (typeof info.sessionId !== "string" || !info.sessionId) L.fail(`${client.name}: serverInfo.sessionId ${JSON.stringify(info.sessionId)}`);
  const byTopic = new Map();
  for (const c of client.channels.values()) {
    if (byTopic.has(c.topic)) L.fail(`${client.name}: topic '${c.topic}' advertised twice (ids ${byTopic.get(c.topic).id}, ${c.id})`);
    byTopic.set(c.topic, c);
  }
  for (const e of expected) {
    const c = byTopic.get(e.topic);
    if (c.encoding !== "cdr" || c.schemaEncoding !== "omgidl") L.fail(`${client.name}: '${e.topic}': encoding '${c.encoding}', schemaEncoding '${c.schemaEncoding}' (expected cdr, omgidl)`);
    if (c.schemaName !== e.schemaName) L.fail(`${client.name}: '${e.topic}': schemaName '${c.schemaName}', expected '${e.schemaName}'`);
    L.messageReader(c.schemaName, c.schema);  // Foxglove's parser reads the advertised schema
  }
  return `serverInfo '${info.name}' (capabilities ${info.capabilities.join(", ")}; session ${info.sessionId}), ${client.channels.size} channels`;
}

async function main() {
  await L.waitForServer(args.url, timeoutMs);
  await checkHandshakes();
  const graph = L.graphTopics(args["topics-hpp"]);
  const expected = [...graph, ...L.DERIVED_CHANNELS];
  const allTopics = expected.map((e) => e.topic);
  const pair = L.readPair(args.pair);
  const bridgeParams = YAML.parse(readFileSync(args["bridge-params"], "utf8"));

  // ---- 2. one client per subprotocol ----
  const primary = open([SDK], "client sdk.v1");
  const other = open([WEBSOCKET], "client websocket.v1");
  for (const c of [primary, other]) {
    await c.waitOpen(timeoutMs);
    await c.waitChannels(allTopics, timeoutMs);
    L.say(`${c.name}: ${checkServerInfoAndChannels(c, expected)}: every one of the ${graph.length} graph topics and ${L.DERIVED_CHANNELS.length} derived channels as cdr/omgidl with its schema`);
  }

  // ---- 3. subscribe to everything, decode everything ----
  const events = [];  // the FK check's inputs, in arrival order
  const keep = (kind) => (message) => events.push({ kind, message });
  const logs = [], statuses = [];
  let rawImage = null;
  const images = [];
  for (const c of primary.channels.values()) {
    const t = c.topic;
    const opts = { decode: true };
    if (t === "vpsc/joint_states") opts.onMessage = keep("joint_state");
    else if (t === "vpsc/foxglove/transforms") opts.onMessage = keep("transforms");
    else if (t === "vpsc/ee_goal") opts.onMessage = keep("ee_goal");
    else if (t === "vpsc/foxglove/log") opts.onMessage = (m) => logs.push(m);
    else if (t === "vpsc/component_status") opts.onMessage = (m) => statuses.push(m);
    else if (t === "vpsc/camera/image") opts.onMessage = (m) => { rawImage = { width: m.width, height: m.height, encoding: m.encoding }; };
    else if (t === "vpsc/foxglove/camera/image") opts.onMessage = (m) => { if (images.length < 5) images.push(m); };
    primary.subscribe(c.id, opts);
  }
  const otherJoints = other.subscribeTopic("vpsc/joint_states");
  const countOf = (client, topic) => client.statsOfTopic(topic)?.decoded ?? 0;
  const armsSeen = () => new Set(events.filter((e) => e.kind === "joint_state").map((e) => e.message.arm)).size;
  const must = [...MUST_CARRY, ...L.DERIVED_CHANNELS.map((d) => d.topic)];
  await L.waitFor(() => must.every((t) => countOf(primary, t) > 0) && countOf(primary, "vpsc/foxglove/transforms") >= 200 &&
      armsSeen() === 2 && images.length >= 3 && rawImage && logs.length > 0 && primary.times.length >= 2 &&
      countOf(other, "vpsc/joint_states") >= 20,
    timeoutMs, "messages on every channel the graph feeds",
    () => `without any: ${must.filter((t) => countOf(primary, t) === 0).join(", ") || "none"}; transforms ${countOf(primary, "vpsc/foxglove/transforms")}, images ${images.length}, time frames ${primary.times.length}`);
  // Everything decoded: no channel had a message its advertised schema could not read.
  let decodedTotal = 0, channelsWithMessages = 0;
  for (const s of primary.received.values()) {
    const c = primary.channels.get(s.channelId);
    if (s.decodeFailures) L.fail(`'${c.topic}' (${c.schemaName}): ${s.decodeFailures} of ${s.count} messages do not decode with the advertised schema: ${s.decodeErrors[0]}`);
    decodedTotal += s.decoded;
    if (s.decoded) channelsWithMessages++;
  }
  if (primary.strayMessages.length) L.fail(`${primary.name}: ${primary.strayMessages.length} messages for subscription ids it never made (${primary.strayMessages.slice(0, 5).join(", ")})`);
  if (other.received.get(otherJoints).decodeFailures) L.fail(`${other.name}: joint states do not decode`);
  L.say(`decoded all ${decodedTotal} messages of ${channelsWithMessages} channels with the advertised schemas alone (${other.name}: ${countOf(other, "vpsc/joint_states")} joint states)`);
  const wall = BigInt(Date.now()) * 1000000n;
  const t0 = primary.times[0], t1 = primary.times[primary.times.length - 1];
  if (t1 < t0) L.fail(`time frames go backwards: ${t0} then ${t1}`);
  if (t1 > wall + 86400n * 1000000000n || t1 < wall - 86400n * 1000000000n) L.fail(`the time frames' ${t1} ns is not today's wall clock (${wall} ns)`);
  L.say(`time: ${primary.times.length} time frames, not decreasing, on the wall clock`);

  // ---- content ----
  const fk = L.checkTransformsAgainstFk({ events: events.slice(), kinBinary: args.kin, pairFile: args.pair, requireAll: false, minPerArm: 50 });
  L.say(`transforms: ${fk.checked.manipulator} manipulator and ${fk.checked.camera_arm} camera-arm joint states, ${fk.frames} frames composed from 'world' equal vpsc-kin links within 1e-9 (largest differences ${fk.maxDp.toExponential(1)} m, ${fk.maxDr.toExponential(1)}); ${fk.unmatched} of ${fk.total} joint states had no transforms with their stamp (lost by a slow client)`);
  const ee = L.checkEeGoalTransforms(events);
  if (ee.matched === 0) L.fail(`no world -> ee_goal transform matched a vpsc/ee_goal message's stamp (${ee.transforms} ee_goal transforms seen)`);
  L.say(`ee_goal: ${ee.matched} world -> ee_goal transforms are the goals' poses`);
  const scene = primary.statsOfTopic("vpsc/foxglove/scene").last.message;
  L.say(`scene: ${L.checkScene(scene, args.scene)} entities are the objects of ${args.scene} (ids, frame, primitive, size, pose within 1e-9)`);
  for (const [i, img] of images.entries()) L.checkJpeg(img, rawImage.width, rawImage.height, `camera JPEG ${i}`);
  const cal = primary.statsOfTopic("vpsc/foxglove/camera/calibration").last.message;
  const f = L.checkCalibration(cal, pair, rawImage.width, rawImage.height, "camera calibration");
  L.say(`camera: ${images.length} JPEGs decode (jpeg-js) to the raw image's ${rawImage.width}x${rawImage.height} (${rawImage.encoding}); calibration ${cal.width}x${cal.height}, f = ${f.toFixed(3)} px from the pair's field of view`);
  if (args["save-image"]) {
    writeFileSync(args["save-image"], images[images.length - 1].data);
    L.say(`saved a decoded camera frame to ${args["save-image"]}`);
  }
  const logCount = L.checkLogs(statuses, logs, false, "log");
  L.say(`log: ${logCount} foxglove::Log messages (from ${new Set(logs.map((l) => l.name)).size} components), each a vpsc/component_status seen with its level, message and stamp, each a change`);
  const description = primary.statsOfTopic("/robot_description").last.message.data;
  const urdf = L.checkCombinedUrdf(description, pair, "/robot_description (channel)");
  const params = await primary.getParameters(["/robot_description"], "robot-description");
  const p = params.parameters.find((x) => x.name === "/robot_description");
  if (!p) L.fail(`getParameters ["/robot_description"]: answered ${JSON.stringify(params.parameters.map((x) => x.name))}`);
  if (p.value !== description) L.fail(`getParameters "/robot_description" differs from the /robot_description channel's text`);
  L.checkCombinedUrdf(p.value, pair, "/robot_description (parameter)");
  L.say(`robot description: getParameters and the channel give one well-formed URDF, ${urdf.links} links (world and every link of both arms' URDFs, prefixed) and ${urdf.joints} joints, a tree under 'world'`);
  // Each arm's own URDF named as its transforms' frames, for a URDF layer per robot.
  const armNames = ["/manipulator/robot_description", "/camera_arm/robot_description"];
  const armParams = await primary.getParameters(armNames, "arm-descriptions");
  for (const [i, arm] of ["manipulator", "camera_arm"].entries()) {
    const v = armParams.parameters.find((x) => x.name === armNames[i]);
    if (!v) L.fail(`getParameters: no '${armNames[i]}' (answered ${JSON.stringify(armParams.parameters.map((x) => x.name))})`);
    L.checkArmUrdf(v.value, pair, arm, `'${armNames[i]}'`);
  }
  L.say(`robot description: ${armNames.join(" and ")} are the arms' URDFs with every link and joint prefixed '<arm>/' as the transforms' frames`);
  if (primary.serverInfo.capabilities.includes("parametersSubscribe")) {
    // Declared: subscribing to updates answers with the current value (the URDFs never change).
    const before = primary.parameterValues.length;
    primary.client.subscribeParameterUpdates(["/robot_description"]);
    await L.waitFor(() => primary.parameterValues.slice(before).some((pv) => pv.parameters.some((x) => x.name === "/robot_description")),
      timeoutMs, "parameterValues after subscribeParameterUpdates");
    const pv = primary.parameterValues.slice(before).find((x) => x.parameters.some((y) => y.name === "/robot_description"));
    if (pv.parameters.find((x) => x.name === "/robot_description").value !== description) L.fail("subscribeParameterUpdates: a /robot_description other than getParameters'");
    primary.client.unsubscribeParameterUpdates(["/robot_description"]);
    await primary.sync("after-parameter-updates", timeoutMs);
    if (primary.statuses.some((x) => x.level === 2)) L.fail(`status errors for good requests: ${primary.statuses.filter((x) => x.level === 2).map((x) => x.message).join("; ")}`);
    L.say("parametersSubscribe: subscribeParameterUpdates answered with the current /robot_description, unsubscribeParameterUpdates accepted");
  }

  // The two first clients have shown what they must; closed, they no longer take the test's CPU (decoding
  // every message of every channel) from the clients below on a busy machine.
  primary.close();
  other.close();

  // ---- 4. bad requests ----
  const limit = (bridgeParams.max_client_frame_kib ?? 64) * 1024;
  const bad = open([WEBSOCKET], "client sending bad requests");
  await bad.waitOpen(timeoutMs);
  await bad.waitChannels(["vpsc/joint_states"], timeoutMs);
  bad.subscribeTopic("vpsc/joint_states");
  const jointId = bad.channelByTopic("vpsc/joint_states").id;
  const unknownChannel = Math.max(...bad.channels.keys()) + 1000;
  const badRequests = [
    ["garbage", () => bad.sendText("{this is not JSON")],
    ["a JSON array", () => bad.sendText("[1, 2, 3]")],
    ["an unknown op", () => bad.sendText(JSON.stringify({ op: "launchRockets" }))],
    ["an unknown channel", () => bad.sendText(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 77, channelId: unknownChannel }] }))],
    ["a duplicate subscription id", () => bad.sendText(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 0, channelId: jointId }] }))],
    ["a client publish (read-only)", () => bad.sendText(JSON.stringify({ op: "advertise", channels: [{ id: 1, topic: "x", encoding: "json", schemaName: "x" }] }))],
    ["a binary frame", () => bad.sendBinary(Uint8Array.from([1, 0, 0, 0, 0, 1, 2, 3]))],
  ];
  const answered = [];
  for (const [what, send] of badRequests) {
    const before = bad.statuses.length;
    send();
    await L.waitFor(() => bad.statuses.length > before || bad.closed, timeoutMs, `a status answer to ${what}`);
    if (bad.closed) L.fail(`after ${what}: the bridge closed the connection (${JSON.stringify(bad.closed)}) instead of a status error`);
    const s = bad.statuses[before];
    if (s.level !== 2) L.fail(`${what}: status level ${s.level} ('${s.message}'), expected 2 (error)`);
    answered.push(`${what}: "${s.message}"`);
    await bad.sync(`after-${answered.length}`, timeoutMs);  // a good request: still connected and answered
  }
  const seen = bad.statsOfTopic("vpsc/joint_states").count;
  await L.waitFor(() => bad.statsOfTopic("vpsc/joint_states").count > seen + 10, timeoutMs, "joint states after the bad requests");
  if (!bad.isOpen) L.fail("the client that sent bad requests was disconnected");
  L.say(`bad requests: each answered with a status error, the client still connected and served:\n  ${answered.join("\n  ")}`);
  // A frame larger than the bridge's limit (max_client_frame_kib): a status error with the client staying
  // connected, or (the issue allows either) the connection closed as "message too big" (1009) -- never
  // a crash: a new client is served afterwards.
  const big = open([WEBSOCKET], "client sending an oversized frame");
  await big.waitOpen(timeoutMs);
  await big.waitChannels(["vpsc/joint_states"], timeoutMs);
  const bigBefore = big.statuses.length;
  big.sendText(JSON.stringify({ op: "getParameters", parameterNames: [], id: "x".repeat(limit) }));
  await L.waitFor(() => big.statuses.length > bigBefore || big.closed || big.parameterValues.length, timeoutMs, `an answer to a ${limit + 40}-byte frame`);
  if (big.parameterValues.length && !big.closed && big.statuses.length === bigBefore) L.fail(`a ${limit + 40}-byte frame was handled as a request (over max_client_frame_kib = ${limit / 1024} KiB)`);
  let bigOutcome;
  if (big.closed) {
    if (big.closed.code !== 1009 && big.closed.code !== 1006) L.fail(`an oversized frame: closed with ${JSON.stringify(big.closed)}, expected a status error or the connection dropped (1009 message too big, or 1006: see the huge frame below)`);
    bigOutcome = `dropped (${big.closed.code}${big.closed.reason ? ` '${big.closed.reason}'` : ""})`;
  } else {
    const s = big.statuses[bigBefore];
    if (s.level !== 2) L.fail(`an oversized frame: status level ${s.level} ('${s.message}'), expected 2 (error)`);
    await big.sync("after-oversized", timeoutMs);
    bigOutcome = `status error "${s.message}", still connected`;
  }
  // A frame far beyond any limit (17 x max_client_frame_kib): the same choice, and still no crash.
  const huge = open([WEBSOCKET], "client sending a huge frame");
  await huge.waitOpen(timeoutMs);
  await huge.waitChannels(["vpsc/joint_states"], timeoutMs);
  const hugeBefore = huge.statuses.length;
  huge.sendText(JSON.stringify({ op: "getParameters", parameterNames: [], id: "y".repeat(17 * limit) }));
  await L.waitFor(() => huge.statuses.length > hugeBefore || huge.closed || huge.parameterValues.length, timeoutMs, `an answer to a ${17 * limit + 40}-byte frame`);
  if (huge.closed) {
    // 1009 as the bridge sends it; or 1006 when the client never saw that close frame: websocketpp drops the
    // TCP connection right after its 1009 while the client may still be sending the frame, and the unread
    // bytes turn the close into a reset that discards the frame on the client's side (seen under load; the
    // bridge's log says 1009). Either way the connection was dropped, as the issue allows.
    if (huge.closed.code !== 1009 && huge.closed.code !== 1006) L.fail(`a huge frame: closed with ${JSON.stringify(huge.closed)}, expected a status error or the connection dropped (1009 message too big, or 1006)`);
    bigOutcome += `; ${17 * limit + 40} bytes: dropped (${huge.closed.code}${huge.closed.reason ? ` '${huge.closed.reason}'` : ""})`;
  } else {
    const st = huge.statuses[hugeBefore];
    if (!st || st.level !== 2) L.fail(`a ${17 * limit + 40}-byte frame was not refused (${st ? `status level ${st.level}` : "answered as a request"})`);
    bigOutcome += `; ${17 * limit + 40} bytes: status error, still connected`;
  }
  const after = open([SDK], "client after the oversized frame");
  await after.waitOpen(timeoutMs);
  await after.waitChannels(allTopics, timeoutMs);
  after.subscribeTopic("vpsc/joint_states");
  await L.waitFor(() => after.statsOfTopic("vpsc/joint_states").decoded >= 5, timeoutMs, "joint states on a new client after the oversized frame");
  L.say(`oversized frames (over max_client_frame_kib = ${limit / 1024} KiB): ${bigOutcome}; a new client is served`);

  // ---- 5. 8 clients, each its own subscriptions ----
  const busy = ["vpsc/joint_states", "vpsc/joint_commands", "vpsc/solver_status", "vpsc/foxglove/transforms",
    "vpsc/foxglove/arms", "vpsc/safe_joint_commands", "vpsc/steps", "vpsc/foxglove/camera/image", "vpsc/visibility",
    "vpsc/viewpoint_goal", "vpsc/camera_pose", "vpsc/foxglove/visibility"];
  const eight = [];
  for (let k = 0; k < 8; k++) eight.push(open(k % 2 ? [WEBSOCKET] : [SDK], `client ${k + 1} of 8`));
  for (const c of eight) { await c.waitOpen(timeoutMs); await c.waitChannels(busy, timeoutMs); }
  const mine = eight.map((c, k) => [busy[k % busy.length], busy[(k + 3) % busy.length], ...(k === 0 ? ["vpsc/foxglove/scene"] : [])]);
  eight.forEach((c, k) => mine[k].forEach((t) => c.subscribeTopic(t)));
  // (the scene is latched: sent once, to a new subscriber)
  const enough = (c, s) => s.decoded >= (c.channels.get(s.channelId).topic === "vpsc/foxglove/scene" ? 1 : 3);
  await L.waitFor(() => eight.every((c) => [...c.received.values()].every((s) => enough(c, s))), timeoutMs,
    "3 messages on each of every client's subscriptions (the latched scene: 1)",
    () => eight.map((c) => `${c.name}: ${[...c.received.values()].map((s) => s.decoded).join("/")}`).join("; "));
  for (const [k, c] of eight.entries()) {
    if (c.strayMessages.length) L.fail(`${c.name}: messages under subscription ids it never made: ${c.strayMessages.slice(0, 5).join(", ")}`);
    for (const s of c.received.values()) if (s.decodeFailures) L.fail(`${c.name}: '${c.channels.get(s.channelId).topic}' does not decode under its own subscription id: ${s.decodeErrors[0]}`);
    const got = [...c.received.values()].filter((s) => s.count).map((s) => c.channels.get(s.channelId).topic);
    if (got.sort().join() !== [...mine[k]].sort().join()) L.fail(`${c.name}: received ${got.join(", ")}; subscribed ${mine[k].join(", ")}`);
  }
  // Client 1 unsubscribes its second channel: after the bridge has answered a later request, nothing more
  // arrives under that id, while its other channel keeps coming, and client 4 (same channel) keeps it.
  const c1 = eight[0];
  const dropped = mine[0][1];  // client 4 subscribed it too
  const dropId = c1.statsOfTopic(dropped).id;
  c1.unsubscribe(dropId);
  await c1.sync("after-unsubscribe", timeoutMs);
  const strayBefore = c1.strayMessages.length;
  const keptId = c1.statsOfTopic(mine[0][0]).id;
  const keptBefore = c1.received.get(keptId).count;
  const sharer = eight.find((c, k) => k > 0 && mine[k].includes(dropped));
  if (!sharer) L.fail(`no other client subscribed '${dropped}' (the test's own subscription plan is wrong)`);
  const sharerBefore = sharer.statsOfTopic(dropped).count;
  await L.waitFor(() => c1.received.get(keptId).count >= keptBefore + 5 && sharer.statsOfTopic(dropped).count >= sharerBefore + 5,
    timeoutMs, "messages after the unsubscribe");
  const late = c1.strayMessages.slice(strayBefore).filter((id) => id === dropId).length;
  if (late) L.fail(`${c1.name}: ${late} messages of '${dropped}' after its unsubscribe was answered`);
  L.say(`8 clients at once (${clients.filter((c) => c.isOpen).length} connected with the ones left from before): each received exactly its own channels under its own subscription ids, all decoded; after client 1's unsubscribe of '${dropped}' no more of it reached client 1, while ${sharer.name} kept receiving it`);
  L.say("OK (the Foxglove WebSocket protocol, every channel decoded with its advertised schema, the content checked against vpsc-kin, the scene and the pair)");
}

L.runMain(main, async () => { for (const c of clients) c.close(); });
