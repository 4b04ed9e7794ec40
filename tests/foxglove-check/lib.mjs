// What the Foxglove checks share (live_check.mjs, slow_client_check.mjs, recording_check.mjs): a test client
// of the Foxglove WebSocket protocol built on Foxglove's own client (@foxglove/ws-protocol over `ws`), decoders
// made from an advertised or stored schema only (@foxglove/omgidl-parser + @foxglove/omgidl-serialization),
// and the content checks of the derived channels against sources independent of the bridge's C++: the
// project's FK through `vpsc-kin links`, the scene and pair files read with the `yaml` package, the JPEG
// decoded by jpeg-js, the URDF parsed here.
//
// Node 18 is enough (a fresh Debian 12 has 18): nothing newer is used.
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import path from "node:path";
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import jpeg from "jpeg-js";
import YAML from "yaml";

const { FoxgloveClient } = wsProtocol;

// ---- reporting, the command line, waiting: shared with the other Node checks ----------------------------------

import { setPrefix, CheckFailure, UsageError, fail, say, atCleanup, runMain, parseArgs, sleep, waitFor }
  from "../tools/check_support.mjs";
export { setPrefix, CheckFailure, UsageError, fail, say, atCleanup, runMain, parseArgs, sleep, waitFor };

// ---- the channels ---------------------------------------------------------------------------------------------

/// The derived channels (solver/foxglove/derived_channels.hpp: DerivedChannels::channels(), docs/foxglove.md),
/// with their Foxglove schema names.
export const DERIVED_CHANNELS = [
  { topic: "vpsc/foxglove/transforms", schemaName: "foxglove::FrameTransforms" },
  { topic: "vpsc/foxglove/scene", schemaName: "foxglove::SceneUpdate" },
  { topic: "vpsc/foxglove/arms", schemaName: "foxglove::SceneUpdate" },
  { topic: "vpsc/foxglove/camera_frustum", schemaName: "foxglove::SceneUpdate" },
  { topic: "vpsc/foxglove/visibility", schemaName: "foxglove::SceneUpdate" },
  { topic: "vpsc/foxglove/viewpoint", schemaName: "foxglove::SceneUpdate" },
  { topic: "vpsc/foxglove/camera/image", schemaName: "foxglove::CompressedImage" },
  { topic: "vpsc/foxglove/camera/calibration", schemaName: "foxglove::CameraCalibration" },
  { topic: "vpsc/foxglove/log", schemaName: "foxglove::Log" },
  { topic: "/robot_description", schemaName: "std_msgs::msg::String" },
];

/// Every graph topic with its type, read from the C++ topic table (components/runtime/topics.hpp: each
/// `TopicSpec kName{"vpsc/...", &vpsc_msgs_Type_desc, ...}`), so that a topic added there is expected here too.
export function graphTopics(topicsHpp) {
  const text = readFileSync(topicsHpp, "utf8");
  const out = [];
  for (const m of text.matchAll(/TopicSpec\s+k\w+\{\s*"([^"]+)",\s*&vpsc_msgs_(\w+)_desc/g)) {
    out.push({ topic: m[1], schemaName: `vpsc_msgs::${m[2]}` });
  }
  if (out.length < 10) fail(`${topicsHpp}: found only ${out.length} TopicSpec entries (has the table's form changed?)`);
  return out;
}

// ---- decoding with the schema alone ---------------------------------------------------------------------------

const readerCache = new Map();
/// A MessageReader for `schemaName` made from the schema text alone (what Foxglove does with an omgidl
/// channel); cached per schema text and name.
export function messageReader(schemaName, schemaText) {
  const key = `${schemaName}\u0000${schemaText}`;
  let reader = readerCache.get(key);
  if (!reader) {
    let definitions;
    try {
      definitions = parseIDL(schemaText);
    } catch (e) {
      fail(`schema '${schemaName}': Foxglove's OMG IDL parser refuses it: ${e.message.split("\n").slice(0, 4).join(" ")}`);
    }
    try {
      reader = new MessageReader(schemaName, definitions);
    } catch (e) {
      fail(`schema '${schemaName}': no message reader: ${e.message}`);
    }
    readerCache.set(key, reader);
  }
  return reader;
}

export const stampNs = (t) => BigInt(t.sec) * 1000000000n + BigInt(t.nanosec ?? t.nsec);

// ---- the test client ------------------------------------------------------------------------------------------

/// One connection to the bridge, as Foxglove's client sees it. Records serverInfo, the advertised channels,
/// status messages, parameter values, time frames and, per subscription, the messages (decoded with the
/// advertised schema, every failure kept).
export class TestClient {
  /// `subprotocols`: what the handshake offers (the bridge must select one of them).
  constructor(url, subprotocols, name = "client") {
    this.name = name;
    this.url = url;
    this.ws = new WebSocket(url, subprotocols);
    this.client = new FoxgloveClient({ ws: this.ws });
    this.opened = false;
    this.closed = null;  // {code, reason} once closed
    this.errors = [];
    this.serverInfo = null;
    this.channels = new Map();          // channel id -> advertised channel
    this.unadvertised = [];
    this.statuses = [];                 // status messages, in order
    this.parameterValues = [];          // parameterValues messages, in order
    this.times = [];                    // time frames' timestamps (bigint ns)
    this.subscriptions = new Map();     // subscription id -> channel id
    this.received = new Map();          // subscription id -> {count, bytes, decodeErrors[], last, onMessage}
    this.keepMessages = new Map();      // subscription id -> array of {timestamp, message} when asked
    this.messageCount = 0;              // every message data frame
    this.strayMessages = [];            // message data for an id this client never subscribed (or after unsubscribe)
    this.ws.on("upgrade", (res) => { this.acceptedProtocol = res.headers["sec-websocket-protocol"]; });
    this.ws.on("unexpected-response", (req, res) => {
      this.refused = { statusCode: res.statusCode, statusMessage: res.statusMessage };
      res.resume();
    });
    this.client.on("open", () => { this.opened = true; });
    this.client.on("error", (e) => { this.errors.push(e?.message ?? String(e)); });
    this.client.on("close", (e) => { this.closed = { code: e.code, reason: String(e.reason ?? "") }; });
    this.client.on("serverInfo", (info) => { this.serverInfo = info; });
    this.client.on("advertise", (channels) => { for (const c of channels) this.channels.set(c.id, c); });
    this.client.on("unadvertise", (ids) => { for (const id of ids) { this.channels.delete(id); this.unadvertised.push(id); } });
    this.client.on("status", (s) => { this.statuses.push(s); });
    this.client.on("parameterValues", (p) => { this.parameterValues.push(p); });
    this.client.on("time", (t) => { this.times.push(t.timestamp); });
    this.client.on("message", (m) => this.#onMessage(m));
  }

  #onMessage({ subscriptionId, timestamp, data }) {
    this.messageCount++;
    const channelId = this.subscriptions.get(subscriptionId);
    const stats = this.received.get(subscriptionId);
    if (channelId === undefined || !stats) {
      this.strayMessages.push(subscriptionId);
      return;
    }
    const channel = this.channels.get(channelId);
    stats.count++;
    stats.bytes += data.byteLength;
    if (!stats.decode) return;
    let message;
    try {
      const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
      message = messageReader(channel.schemaName, channel.schema).readMessage(bytes);
    } catch (e) {
      if (stats.decodeErrors.length < 5) stats.decodeErrors.push(e.message);
      stats.decodeFailures++;
      return;
    }
    stats.decoded++;
    stats.last = { timestamp, message };
    const kept = this.keepMessages.get(subscriptionId);
    if (kept && (stats.keepLimit === 0 || kept.length < stats.keepLimit)) kept.push({ timestamp, message });
    if (stats.onMessage) stats.onMessage(message, timestamp);
  }

  /// Resolves once the handshake is done, or fails (with the HTTP status when the server refused it).
  async waitOpen(timeoutMs = 20000) {
    await waitFor(() => this.opened || this.refused || this.closed, timeoutMs, `${this.name}: the connection to ${this.url}`);
    if (!this.opened) {
      fail(`${this.name}: connection to ${this.url} not opened: ${this.refused ? `HTTP ${this.refused.statusCode}` : `closed ${JSON.stringify(this.closed)}`} ${this.errors.join("; ")}`);
    }
  }

  /// Waits for serverInfo and for the advertised channels to include every topic of `topics`.
  async waitChannels(topics, timeoutMs = 30000) {
    await waitFor(() => this.serverInfo && topics.every((t) => this.channelByTopic(t)), timeoutMs,
      `${this.name}: serverInfo and the advertise of ${topics.length} topics`,
      () => `serverInfo ${this.serverInfo ? "received" : "missing"}, missing topics: ${topics.filter((t) => !this.channelByTopic(t)).join(", ")}`);
  }

  channelByTopic(topic) {
    for (const c of this.channels.values()) if (c.topic === topic) return c;
    return null;
  }

  /// Subscribes to a channel: `decode` (default true) decodes every message with the advertised schema;
  /// `keep` keeps the decoded messages (at most `keepLimit`, 0 = all). Returns the subscription id.
  subscribe(channelId, { decode = true, keep = false, keepLimit = 0, onMessage = null } = {}) {
    const id = this.client.subscribe(channelId);
    this.subscriptions.set(id, channelId);
    this.received.set(id, { channelId, count: 0, bytes: 0, decoded: 0, decodeFailures: 0, decodeErrors: [], last: null, decode, keepLimit, onMessage });
    if (keep) this.keepMessages.set(id, []);
    return id;
  }
  subscribeTopic(topic, options) {
    const c = this.channelByTopic(topic);
    if (!c) fail(`${this.name}: topic '${topic}' is not advertised`);
    return this.subscribe(c.id, options);
  }
  unsubscribe(id) {
    this.client.unsubscribe(id);
    this.subscriptions.delete(id);
    this.received.delete(id);
  }
  statsOfTopic(topic) {
    const c = this.channelByTopic(topic);
    for (const [id, s] of this.received) if (c && s.channelId === c.id) return { id, ...s };
    return null;
  }
  kept(topic) {
    const s = this.statsOfTopic(topic);
    return s ? this.keepMessages.get(s.id) ?? [] : [];
  }

  /// getParameters and the answer with this request id.
  async getParameters(names, id, timeoutMs = 20000) {
    this.client.getParameters(names, id);
    await waitFor(() => this.parameterValues.some((p) => p.id === id), timeoutMs, `${this.name}: parameterValues for request '${id}'`);
    return this.parameterValues.find((p) => p.id === id);
  }

  /// A round trip that proves the server has handled everything sent before it (requests are handled in order).
  async sync(tag, timeoutMs = 20000) {
    return this.getParameters([], `sync-${tag}`, timeoutMs);
  }

  sendText(text) { this.ws.send(text); }
  sendBinary(bytes) { this.ws.send(bytes, { binary: true }); }
  get isOpen() { return this.ws.readyState === WebSocket.OPEN; }
  close() { try { this.ws.terminate(); } catch { /* already closed */ } }
}

/// Waits until a WebSocket server answers a handshake at `url` (the bridge may still be starting: refused
/// connections are retried every 200 ms).
export async function waitForServer(url, timeoutMs) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const r = await handshake(url, ["foxglove.sdk.v1"]);
    if (r.accepted || r.refused) return;
    if (Date.now() > end) fail(`no WebSocket server at ${url} after ${timeoutMs / 1000} s (${r.error ?? "timeout"})`);
    await sleep(200);
  }
}

/// Opens a connection offering `subprotocols` and reports how the server answered: {accepted, protocol} or
/// {refused: statusCode}.
export async function handshake(url, subprotocols, timeoutMs = 20000) {
  return new Promise((resolve) => {
    const ws = new WebSocket(url, subprotocols);
    const timer = setTimeout(() => { ws.terminate(); resolve({ timeout: true }); }, timeoutMs);
    ws.on("unexpected-response", (req, res) => {
      clearTimeout(timer);
      res.resume();
      resolve({ refused: res.statusCode });
      req.destroy();
    });
    ws.on("open", () => { clearTimeout(timer); const protocol = ws.protocol; ws.terminate(); resolve({ accepted: true, protocol }); });
    ws.on("error", (e) => { clearTimeout(timer); resolve({ error: e.message }); });
  });
}

// ---- geometry -------------------------------------------------------------------------------------------------

/// Rotation matrix (row-major 3x3 array) of a unit quaternion {x, y, z, w}.
export function quatToMat({ x, y, z, w }) {
  const n = Math.hypot(x, y, z, w);
  x /= n; y /= n; z /= n; w /= n;
  return [
    1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
    2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
    2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
  ];
}
const matMul = (a, b) => {
  const r = new Array(9).fill(0);
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) r[3 * i + j] += a[3 * i + k] * b[3 * k + j];
  return r;
};
const matVec = (a, v) => [0, 1, 2].map((i) => a[3 * i] * v[0] + a[3 * i + 1] * v[1] + a[3 * i + 2] * v[2]);
/// A rigid transform {R (row-major 3x3), p [x, y, z]}; compose(A, B) = A * B.
export const compose = (A, B) => ({ R: matMul(A.R, B.R), p: matVec(A.R, B.p).map((v, i) => v + A.p[i]) });
export const fromTranslationQuat = (t, q) => ({ R: quatToMat(q), p: [t.x, t.y, t.z] });
/// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll) (docs/conventions.md).
export function rpyToMat([r, p, y]) {
  const cr = Math.cos(r), sr = Math.sin(r), cp = Math.cos(p), sp = Math.sin(p), cy = Math.cos(y), sy = Math.sin(y);
  return [
    cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
    sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
    -sp, cp * sr, cp * cr,
  ];
}
/// The largest difference between two transforms: position (m) and rotation-matrix entries.
export function transformError(A, B) {
  let dp = 0, dr = 0;
  for (let i = 0; i < 3; i++) dp = Math.max(dp, Math.abs(A.p[i] - B.p[i]));
  for (let i = 0; i < 9; i++) dr = Math.max(dr, Math.abs(A.R[i] - B.R[i]));
  return { dp, dr };
}

// ---- the project's FK, independently: vpsc-kin links ----------------------------------------------------------

/// World poses of every link of `arm` for each configuration (arrays of joint values): vpsc-kin links --stdin,
/// one call for all. Returns an array (per configuration) of Map frame -> transform.
export function kinLinks(kinBinary, pairFile, arm, configurations) {
  if (!configurations.length) return [];
  const input = configurations.map((q) => Array.from(q).map((v) => v.toPrecision(17)).join(" ")).join("\n") + "\n";
  let out;
  try {
    out = execFileSync(kinBinary, ["links", pairFile, arm, "--stdin"], { input, encoding: "utf8", maxBuffer: 1 << 30 });
  } catch (e) {
    fail(`vpsc-kin links ${pairFile} ${arm}: ${e.stderr || e.message}`);
  }
  const result = configurations.map(() => new Map());
  for (const line of out.split("\n")) {
    if (!line) continue;
    const o = JSON.parse(line);
    const [px, py, pz] = o.position_m;
    const [x, y, z, w] = o.orientation_xyzw;
    result[o.configuration].set(o.frame, { R: quatToMat({ x, y, z, w }), p: [px, py, pz] });
  }
  return result;
}

// ---- transforms against the FK --------------------------------------------------------------------------------

/// Follows FrameTransforms messages as Foxglove's 3D panel does: the latest transform of each child frame
/// wins. worldPose(frame) composes the chain from "world" (failing on a loop or a frame without a path to it).
export class FrameTree {
  constructor() { this.parent = new Map(); }
  apply(message) {
    for (const t of message.transforms) {
      if (!t.child_frame_id || !t.parent_frame_id) fail(`a FrameTransform with an empty frame id: ${JSON.stringify(t)}`);
      if (t.child_frame_id === t.parent_frame_id) fail(`a FrameTransform from '${t.parent_frame_id}' to itself`);
      this.parent.set(t.child_frame_id, { parent: t.parent_frame_id, T: fromTranslationQuat(t.translation, t.rotation) });
    }
  }
  worldPose(frame) {
    let T = { R: [1, 0, 0, 0, 1, 0, 0, 0, 1], p: [0, 0, 0] };
    const seen = new Set();
    for (let f = frame; f !== "world"; ) {
      if (seen.has(f)) fail(`the frame tree has a loop through '${f}'`);
      seen.add(f);
      const e = this.parent.get(f);
      if (!e) return null;
      T = compose(e.T, T);
      f = e.parent;
    }
    return T;
  }
}

/// Checks the transforms channel against the project's FK of the joint states: for every joint state
/// (vpsc/joint_states, arm, header.stamp, positions), the FrameTransforms message(s) with the same stamp give
/// every frame `vpsc-kin links` prints for that arm (the arm's links "ARM/LINK", the camera's optical frame)
/// at the pose vpsc-kin computes, within `tolerance` (m, and rotation-matrix entries). `events`: the two
/// channels' decoded messages in the order they arrived / were recorded: {kind: "joint_state"|"transforms",
/// message}. `requireAll`: every joint state must have its transforms (a recording; live, a slow client may
/// lose some). Returns a summary {checked: {arm: n}, frames, unmatched, maxDp, maxDr}.
export function checkTransformsAgainstFk({ events, kinBinary, pairFile, tolerance = 1e-9, requireAll, minPerArm }) {
  // Replay in order; snapshot the tree at each stamp that had transforms, per arm.
  const tree = new FrameTree();
  const treeAt = new Map();  // `${stamp}|${arm}` -> the tree (child -> parent, transform) after that message
  const pending = [];        // joint states {arm, stamp, q}
  const transformStamps = new Set();
  for (const e of events) {
    if (e.kind === "transforms") {
      tree.apply(e.message);
      // Keyed by stamp and arm (the child frames' "ARM/" prefix): both arms' states may share a stamp, and
      // a live client may have lost one arm's message of it.
      const keys = new Set();
      for (const t of e.message.transforms) {
        const arm = t.child_frame_id.split("/")[0];
        keys.add(`${stampNs(t.timestamp)}|${arm}`);
        transformStamps.add(stampNs(t.timestamp).toString());
      }
      const snapshot = new Map(tree.parent);
      for (const k of keys) treeAt.set(k, snapshot);
    } else if (e.kind === "joint_state") {
      const js = e.message;
      pending.push({ arm: js.arm, stamp: stampNs(js.header.stamp).toString(), q: Array.from(js.position) });
    }
  }
  const byArm = new Map();
  let unmatched = 0;
  for (const js of pending) {
    js.key = `${js.stamp}|${js.arm}`;
    if (!treeAt.has(js.key)) { unmatched++; continue; }
    if (!byArm.has(js.arm)) byArm.set(js.arm, []);
    byArm.get(js.arm).push(js);
  }
  if (requireAll && unmatched) fail(`${unmatched} of ${pending.length} joint states have no FrameTransforms with their stamp`);
  const summary = { checked: {}, frames: 0, unmatched, total: pending.length, maxDp: 0, maxDr: 0 };
  for (const [arm, states] of byArm) {
    if (arm !== "manipulator" && arm !== "camera_arm") fail(`a joint state for an unknown arm '${arm}'`);
    const fk = kinLinks(kinBinary, pairFile, arm, states.map((s) => s.q));
    states.forEach((js, i) => {
      const snapshot = new FrameTree();
      snapshot.parent = treeAt.get(js.key);
      for (const [frame, expected] of fk[i]) {
        const got = snapshot.worldPose(frame);
        if (!got) fail(`${arm} joint state at ${js.stamp} ns: frame '${frame}' has no path to 'world' in the transforms (frames: ${[...snapshot.parent.keys()].join(", ")})`);
        const { dp, dr } = transformError(got, expected);
        summary.maxDp = Math.max(summary.maxDp, dp);
        summary.maxDr = Math.max(summary.maxDr, dr);
        if (dp > tolerance || dr > tolerance) {
          fail(`${arm} joint state at ${js.stamp} ns (q = ${js.q.join(", ")}): frame '${frame}' composed from the transforms is ${JSON.stringify(got.p)}, vpsc-kin links says ${JSON.stringify(expected.p)} (position off by ${dp.toExponential(2)} m, rotation by ${dr.toExponential(2)}; tolerance ${tolerance})`);
        }
        summary.frames++;
      }
    });
    summary.checked[arm] = states.length;
  }
  for (const arm of ["manipulator", "camera_arm"]) {
    if ((summary.checked[arm] ?? 0) < minPerArm) {
      fail(`only ${summary.checked[arm] ?? 0} ${arm} joint states matched a FrameTransforms message (need ${minPerArm}; ${unmatched} of ${pending.length} joint states unmatched, ${transformStamps.size} transform stamps)`);
    }
  }
  return summary;
}

/// The world -> "ee_goal" transform equals each vpsc/ee_goal's pose (same stamp). Returns how many matched.
export function checkEeGoalTransforms(events, tolerance = 1e-12) {
  const goals = new Map();
  const seen = [];
  for (const e of events) {
    if (e.kind === "ee_goal") goals.set(stampNs(e.message.header.stamp).toString(), e.message.pose);
    if (e.kind === "transforms") for (const t of e.message.transforms) if (t.child_frame_id === "ee_goal") seen.push(t);
  }
  let matched = 0;
  for (const t of seen) {
    if (t.parent_frame_id !== "world") fail(`the ee_goal frame's parent is '${t.parent_frame_id}', expected 'world'`);
    const pose = goals.get(stampNs(t.timestamp).toString());
    if (!pose) continue;
    const got = fromTranslationQuat(t.translation, t.rotation);
    const want = fromTranslationQuat(pose.position, pose.orientation);
    const { dp, dr } = transformError(got, want);
    if (dp > tolerance || dr > tolerance) fail(`the ee_goal frame at ${stampNs(t.timestamp)} ns is not the goal's pose (off by ${dp} m, ${dr})`);
    matched++;
  }
  return { transforms: seen.length, matched };
}

// ---- the scene ------------------------------------------------------------------------------------------------

/// The scene's objects (a scene file read with the yaml package) are the SceneUpdate's entities: one per
/// object, id = name, frame "world", a cube (box: size), sphere (diameter 2r) or cylinder (2r, 2r, length;
/// axis = the pose's z) at the object's pose; a capsule as a cylinder between two spheres. Returns the count.
export function checkScene(update, scenePath, tolerance = 1e-9) {
  const scene = YAML.parse(readFileSync(scenePath, "utf8"));
  const objects = scene.objects ?? [];
  const entities = new Map(update.entities.map((e) => [e.id, e]));
  if (entities.size !== update.entities.length) fail(`the scene update has duplicate entity ids`);
  const names = objects.map((o) => o.name);
  const extra = [...entities.keys()].filter((id) => !names.includes(id));
  const missing = names.filter((n) => !entities.has(n));
  if (missing.length || extra.length) fail(`scene '${scene.name}': entities ${[...entities.keys()].join(", ")}; objects ${names.join(", ")} (missing ${missing.join(", ") || "none"}, extra ${extra.join(", ") || "none"})`);
  const near = (a, b, what) => { if (!(Math.abs(a - b) <= tolerance)) fail(`scene object ${what}: the SceneUpdate has ${a}, ${scenePath} says ${b}`); };
  const samePose = (pose, object, what) => {
    const R = rpyToMat(object.pose.rpy ?? [0, 0, 0]);
    const got = fromTranslationQuat(pose.position, pose.orientation);
    ["x", "y", "z"].forEach((k, i) => near(pose.position[k], object.pose.xyz[i], `${what} position.${k}`));
    const { dr } = transformError(got, { R, p: got.p });
    if (dr > tolerance) fail(`scene object ${what}: orientation ${JSON.stringify(pose.orientation)} is not rpy ${JSON.stringify(object.pose.rpy)} (off by ${dr})`);
  };
  for (const o of objects) {
    const e = entities.get(o.name);
    if (e.frame_id !== "world") fail(`scene entity '${o.name}': frame '${e.frame_id}', expected 'world'`);
    const counts = `cubes ${e.cubes.length}, spheres ${e.spheres.length}, cylinders ${e.cylinders.length}`;
    if (o.type === "box") {
      if (e.cubes.length !== 1 || e.spheres.length || e.cylinders.length) fail(`scene entity '${o.name}' (box): ${counts}, expected one cube`);
      samePose(e.cubes[0].pose, o, `'${o.name}'`);
      ["x", "y", "z"].forEach((k, i) => near(e.cubes[0].size[k], o.size[i], `'${o.name}' size.${k}`));
    } else if (o.type === "sphere") {
      if (e.spheres.length !== 1 || e.cubes.length || e.cylinders.length) fail(`scene entity '${o.name}' (sphere): ${counts}, expected one sphere`);
      samePose(e.spheres[0].pose, o, `'${o.name}'`);
      ["x", "y", "z"].forEach((k) => near(e.spheres[0].size[k], 2 * o.radius, `'${o.name}' diameter ${k}`));
    } else if (o.type === "cylinder") {
      if (e.cylinders.length !== 1 || e.cubes.length || e.spheres.length) fail(`scene entity '${o.name}' (cylinder): ${counts}, expected one cylinder`);
      samePose(e.cylinders[0].pose, o, `'${o.name}'`);
      near(e.cylinders[0].size.x, 2 * o.radius, `'${o.name}' diameter x`);
      near(e.cylinders[0].size.y, 2 * o.radius, `'${o.name}' diameter y`);
      near(e.cylinders[0].size.z, o.length, `'${o.name}' length`);
    } else if (o.type === "capsule") {
      if (e.cylinders.length !== 1 || e.spheres.length !== 2) fail(`scene entity '${o.name}' (capsule): ${counts}, expected a cylinder and two spheres`);
      samePose(e.cylinders[0].pose, o, `'${o.name}'`);
      near(e.cylinders[0].size.z, o.length, `'${o.name}' length`);
      for (const s of e.spheres) near(s.size.x, 2 * o.radius, `'${o.name}' end sphere diameter`);
    } else {
      fail(`${scenePath}: object '${o.name}' has a type '${o.type}' this check does not know`);
    }
  }
  return objects.length;
}

// ---- the pair file --------------------------------------------------------------------------------------------

export function readPair(pairFile) {
  const pair = YAML.parse(readFileSync(pairFile, "utf8"));
  const dir = path.dirname(pairFile);
  return {
    name: pair.name,
    urdf: { manipulator: path.resolve(dir, pair.manipulator.urdf), camera_arm: path.resolve(dir, pair.camera_arm.urdf) },
    imageSize: pair.camera_arm.camera.image_size,
    diagonalFovDeg: pair.camera_arm.camera.diagonal_fov_deg,
  };
}

// ---- the image ------------------------------------------------------------------------------------------------

/// The CompressedImage decodes (jpeg-js) to width x height. Returns the decoded image.
export function checkJpeg(image, width, height, what) {
  if (image.format !== "jpeg") fail(`${what}: format '${image.format}', expected 'jpeg'`);
  if (image.frame_id !== "camera_optical") fail(`${what}: frame '${image.frame_id}', expected 'camera_optical'`);
  let decoded;
  try {
    decoded = jpeg.decode(image.data, { useTArray: true, formatAsRGBA: false, maxMemoryUsageInMB: 256 });
  } catch (e) {
    fail(`${what}: the JPEG (${image.data.length} bytes) does not decode: ${e.message}`);
  }
  if (decoded.width !== width || decoded.height !== height) fail(`${what}: the JPEG is ${decoded.width}x${decoded.height}, the camera's image ${width}x${height}`);
  // A rendered view, not a blank frame: some spread of grey levels.
  let lo = 255, hi = 0;
  for (let i = 0; i < decoded.data.length; i += 97) { lo = Math.min(lo, decoded.data[i]); hi = Math.max(hi, decoded.data[i]); }
  if (hi - lo < 20) fail(`${what}: the decoded JPEG is nearly uniform (grey levels ${lo}-${hi}): no picture`);
  return decoded;
}

/// The CameraCalibration: the image's size, pinhole K from the pair's diagonal field of view (scaled to the
/// image's size), no distortion, R identity, P = [K | 0].
export function checkCalibration(cal, pair, width, height, what) {
  if (cal.width !== width || cal.height !== height) fail(`${what}: ${cal.width}x${cal.height}, the image is ${width}x${height}`);
  if (cal.frame_id !== "camera_optical") fail(`${what}: frame '${cal.frame_id}', expected 'camera_optical'`);
  const [pw, ph] = pair.imageSize;
  const f = (0.5 * Math.hypot(pw, ph)) / Math.tan((pair.diagonalFovDeg * Math.PI) / 360) * (width / pw);
  const K = Array.from(cal.K);
  const tol = 1e-6 * f;
  if (Math.abs(K[0] - f) > tol || Math.abs(K[4] - f) > tol) fail(`${what}: focal lengths ${K[0]}, ${K[4]} px; the pair's field of view gives ${f} px`);
  const centreOk = (c, n) => Math.abs(c - n / 2) <= 1e-9 || Math.abs(c - (n - 1) / 2) <= 1e-9;
  if (!centreOk(K[2], width) || !centreOk(K[5], height)) fail(`${what}: principal point (${K[2]}, ${K[5]}) is not the image centre`);
  if (K[1] !== 0 || K[3] !== 0 || K[6] !== 0 || K[7] !== 0 || K[8] !== 1) fail(`${what}: K ${K.join(", ")} is not a pinhole matrix`);
  const R = Array.from(cal.R);
  if (R.some((v, i) => v !== (i % 4 === 0 ? 1 : 0))) fail(`${what}: R ${R.join(", ")} is not the identity`);
  const P = Array.from(cal.P);
  const Pwant = [K[0], K[1], K[2], 0, K[3], K[4], K[5], 0, K[6], K[7], K[8], 0];
  if (P.some((v, i) => Math.abs(v - Pwant[i]) > tol)) fail(`${what}: P ${P.join(", ")} is not [K | 0]`);
  if (Array.from(cal.D).some((v) => v !== 0)) fail(`${what}: distortion ${Array.from(cal.D).join(", ")}, expected none`);
  return f;
}

// ---- the URDF -------------------------------------------------------------------------------------------------

/// A small XML reader, enough to tell a well-formed URDF (elements, attributes in quotes, comments, the XML
/// declaration, entities): every tag closed in order, one root. Returns the root element
/// {name, attrs, children}. Fails naming the position of the first problem.
export function parseXml(text, what) {
  const root = { name: "#document", attrs: {}, children: [] };
  const stack = [root];
  let i = 0;
  const where = () => `${what}: at offset ${i} (line ${text.slice(0, i).split("\n").length})`;
  while (i < text.length) {
    const lt = text.indexOf("<", i);
    const chunk = lt < 0 ? text.slice(i) : text.slice(i, lt);
    if (/[^\s]/.test(chunk) && stack.length === 1) fail(`${where()}: text outside the root element`);
    if (/&(?!(amp|lt|gt|quot|apos|#[0-9]+|#x[0-9a-fA-F]+);)/.test(chunk)) fail(`${where()}: a bare '&'`);
    if (lt < 0) break;
    i = lt;
    if (text.startsWith("<!--", i)) {
      const end = text.indexOf("-->", i);
      if (end < 0) fail(`${where()}: an unclosed comment`);
      i = end + 3;
    } else if (text.startsWith("<?", i)) {
      const end = text.indexOf("?>", i);
      if (end < 0) fail(`${where()}: an unclosed processing instruction`);
      i = end + 2;
    } else if (text.startsWith("</", i)) {
      const m = /^<\/([A-Za-z_][\w.:-]*)\s*>/.exec(text.slice(i));
      if (!m) fail(`${where()}: a malformed closing tag`);
      const open = stack.pop();
      if (open.name !== m[1]) fail(`${where()}: </${m[1]}> closes <${open.name}>`);
      i += m[0].length;
    } else {
      const m = /^<([A-Za-z_][\w.:-]*)((?:\s+[A-Za-z_][\w.:-]*\s*=\s*(?:"[^"<]*"|'[^'<]*'))*)\s*(\/?)>/.exec(text.slice(i));
      if (!m) fail(`${where()}: a malformed tag '${text.slice(i, i + 40)}'`);
      const attrs = {};
      for (const a of m[2].matchAll(/([A-Za-z_][\w.:-]*)\s*=\s*(?:"([^"]*)"|'([^']*)')/g)) {
        if (a[1] in attrs) fail(`${where()}: attribute '${a[1]}' given twice`);
        attrs[a[1]] = a[2] ?? a[3];
      }
      const element = { name: m[1], attrs, children: [] };
      if (stack.length === 1 && root.children.length) fail(`${where()}: a second root element <${m[1]}>`);
      stack[stack.length - 1].children.push(element);
      if (!m[3]) stack.push(element);
      i += m[0].length;
    }
  }
  if (stack.length !== 1) fail(`${what}: <${stack[stack.length - 1].name}> is never closed`);
  if (root.children.length !== 1) fail(`${what}: no root element`);
  return root.children[0];
}

/// The combined URDF: a <robot> whose links are "world" and every link of both arms' URDF files prefixed
/// "ARM/", every joint's parent and child one of them, each link the child of exactly one joint except
/// "world" (a tree rooted at world). Returns {links, joints}.
export function checkCombinedUrdf(text, pair, what) {
  const robot = parseXml(text, what);
  if (robot.name !== "robot") fail(`${what}: the root element is <${robot.name}>, expected <robot>`);
  const links = robot.children.filter((c) => c.name === "link").map((c) => c.attrs.name);
  const joints = robot.children.filter((c) => c.name === "joint");
  const linkSet = new Set(links);
  if (linkSet.size !== links.length) fail(`${what}: a link name given twice`);
  if (!linkSet.has("world")) fail(`${what}: no link 'world'`);
  for (const arm of ["manipulator", "camera_arm"]) {
    const own = parseXml(readFileSync(pair.urdf[arm], "utf8"), pair.urdf[arm]);
    const ownLinks = own.children.filter((c) => c.name === "link").map((c) => c.attrs.name);
    const missing = ownLinks.filter((l) => !linkSet.has(`${arm}/${l}`));
    if (missing.length) fail(`${what}: links of ${pair.urdf[arm]} missing as '${arm}/...': ${missing.join(", ")}`);
  }
  const childOf = new Map();
  for (const j of joints) {
    const parent = j.children.find((c) => c.name === "parent")?.attrs.link;
    const child = j.children.find((c) => c.name === "child")?.attrs.link;
    if (!linkSet.has(parent) || !linkSet.has(child)) fail(`${what}: joint '${j.attrs.name}' joins '${parent}' and '${child}', not both links of the URDF`);
    if (childOf.has(child)) fail(`${what}: link '${child}' is the child of two joints`);
    childOf.set(child, parent);
  }
  for (const l of links) {
    if (l === "world") { if (childOf.has(l)) fail(`${what}: 'world' is a joint's child`); continue; }
    const seen = new Set();
    let f = l;
    while (f !== "world") {
      if (seen.has(f) || !childOf.has(f)) fail(`${what}: link '${l}' is not below 'world'`);
      seen.add(f);
      f = childOf.get(f);
    }
  }
  return { links: links.length, joints: joints.length };
}

/// One arm's own URDF (the /<arm>/robot_description parameter): exactly the links and joints of its file,
/// each renamed `<arm>/<name>` as the arm's transforms name their frames, the joints joining the renamed
/// links, one root link and no 'world'. Returns the root link.
export function checkArmUrdf(text, pair, arm, what) {
  const robot = parseXml(text, what);
  if (robot.name !== "robot") fail(`${what}: the root element is <${robot.name}>, expected <robot>`);
  const own = parseXml(readFileSync(pair.urdf[arm], "utf8"), pair.urdf[arm]);
  const linksOf = (r) => r.children.filter((c) => c.name === "link").map((c) => c.attrs.name);
  const jointsOf = (r, prefix) => r.children.filter((c) => c.name === "joint").map((j) =>
    `${prefix}${j.attrs.name}: ${prefix}${j.children.find((c) => c.name === "parent")?.attrs.link} -> ${prefix}${j.children.find((c) => c.name === "child")?.attrs.link}`);
  const sorted = (a) => [...a].sort().join(", ");
  const links = linksOf(robot);
  const expected = linksOf(own).map((l) => `${arm}/${l}`);
  if (sorted(links) !== sorted(expected)) fail(`${what}: links ${sorted(links)}, expected those of ${pair.urdf[arm]} prefixed '${arm}/': ${sorted(expected)}`);
  const joints = jointsOf(robot, "");
  const expectedJoints = jointsOf(own, `${arm}/`);
  if (sorted(joints) !== sorted(expectedJoints)) fail(`${what}: joints ${sorted(joints)}, expected ${sorted(expectedJoints)}`);
  const children = new Set(joints.map((j) => j.split(" -> ")[1]));
  const roots = links.filter((l) => !children.has(l));
  if (roots.length !== 1) fail(`${what}: ${roots.length} root links (${roots.join(", ")}), expected one`);
  return roots[0];
}

// ---- logs ------------------------------------------------------------------------------------------------------

/// vpsc_msgs::StatusLevel (STATUS_OK, STATUS_WARN, STATUS_ERROR) -> foxglove::LogLevel (INFO 2, WARNING 3,
/// ERROR 4).
const LOG_LEVEL_OF_STATUS = [2, 3, 4];

/// The foxglove::Log messages against the vpsc/component_status messages they come from: each log is a status
/// seen (same component, stamp, message, level mapped), and a component's consecutive logs differ (a log on
/// every change, not on every heartbeat). `statuses`, `logs`: decoded messages. `everyComponent`: each
/// component with a status has a log (true when the logs were followed from the start, as a recording does;
/// live, a client that joins later sees only the changes after it joined). Returns the number of logs.
export function checkLogs(statuses, logs, everyComponent, what) {
  const key = (name, stamp, message, level) => `${name}\u0000${stamp}\u0000${message}\u0000${level}`;
  const published = new Set(statuses.map((s) => key(s.component_name ?? s.component, stampNs(s.header.stamp), s.message, LOG_LEVEL_OF_STATUS[s.level])));
  const last = new Map();
  for (const log of logs) {
    const k = key(log.name, stampNs(log.timestamp), log.message, log.level);
    if (!published.has(k)) fail(`${what}: a foxglove::Log from '${log.name}' (level ${log.level}, "${log.message}", ${stampNs(log.timestamp)} ns) matches no vpsc/component_status seen`);
    const prev = last.get(log.name);
    if (prev && prev.level === log.level && prev.message === log.message) fail(`${what}: two consecutive logs from '${log.name}' with the same level and message ("${log.message}"): a log per heartbeat, not per change`);
    last.set(log.name, log);
  }
  if (everyComponent) {
    const names = new Set(statuses.map((s) => s.component_name ?? s.component));
    const missing = [...names].filter((n) => !last.has(n));
    if (missing.length) fail(`${what}: no foxglove::Log from ${missing.join(", ")} (their vpsc/component_status is there)`);
  }
  return logs.length;
}

// ---- processes ------------------------------------------------------------------------------------------------

/// Resident memory of a process (kB), from /proc/PID/status.
export function vmRssKb(pid) {
  const m = /VmRSS:\s+(\d+) kB/.exec(readFileSync(`/proc/${pid}/status`, "utf8"));
  if (!m) fail(`/proc/${pid}/status has no VmRSS line`);
  return Number(m[1]);
}
