// The content checks of lib.mjs can fail: each is given right content (it must pass) and content made wrong
// in one detail (it must refuse it, naming what is wrong). The right content is a recording exported with
// the derived channels (`vpsc-bag export --foxglove` of tests/data/bags/box_session.mcap; a ctest in
// tests/cli/CMakeLists.txt makes it):
//   node selftest.mjs --mcap EXPORT.mcap --pair PAIR.yaml --scene SCENE.yaml --kin VPSC_KIN
// Exit 0 with a last line "foxglove-selftest: OK ..." when every wrong input was refused and every right one
// passed.
import { readFileSync } from "node:fs";
import { McapIndexedReader } from "@mcap/core";
import jpeg from "jpeg-js";
import * as L from "./lib.mjs";

L.setPrefix("foxglove-selftest");
const usage = "usage: node selftest.mjs --mcap EXPORT.mcap --pair FILE --scene FILE --kin VPSC_KIN";
const args = L.parseArgs(process.argv.slice(2), { mcap: { required: true }, pair: { required: true }, scene: { required: true }, kin: { required: true } }, usage);
let refused = 0;

const clone = (v) => JSON.parse(JSON.stringify(v, (k, x) => (typeof x === "bigint" ? { __big: x.toString() } : ArrayBuffer.isView(x) ? Array.from(x) : x)),
  (k, x) => (x && typeof x === "object" && "__big" in x ? BigInt(x.__big) : x));
function passes(what, fn) {
  try { fn(); } catch (e) { L.fail(`${what}: right content refused: ${e.message}`); }
}
function refuses(what, pattern, fn) {
  try {
    fn();
  } catch (e) {
    if (!(e instanceof L.CheckFailure)) L.fail(`${what}: not a check failure but ${e.stack}`);
    if (!pattern.test(e.message)) L.fail(`${what}: refused, but with "${e.message}" (expected ${pattern})`);
    refused++;
    return;
  }
  L.fail(`${what}: the wrong content passed the check`);
}

async function main() {
  const bytes = readFileSync(args.mcap);
  const reader = await McapIndexedReader.Initialize({ readable: { size: async () => BigInt(bytes.length), read: async (o, s) => bytes.subarray(Number(o), Number(o + s)) } });
  const decoders = new Map();
  for (const c of reader.channelsById.values()) {
    const s = reader.schemasById.get(c.schemaId);
    decoders.set(c.id, { topic: c.topic, reader: L.messageReader(s.name, new TextDecoder().decode(s.data)) });
  }
  const byTopic = new Map();
  const events = [];
  for await (const m of reader.readMessages()) {
    const d = decoders.get(m.channelId);
    const message = d.reader.readMessage(m.data);
    if (!byTopic.has(d.topic)) byTopic.set(d.topic, []);
    byTopic.get(d.topic).push(message);
    const kind = { "vpsc/joint_states": "joint_state", "vpsc/foxglove/transforms": "transforms", "vpsc/ee_goal": "ee_goal" }[d.topic];
    if (kind) events.push({ kind, message: clone(message) });
  }
  const pair = L.readPair(args.pair);
  const fkArgs = (ev) => ({ events: ev, kinBinary: args.kin, pairFile: args.pair, requireAll: true, minPerArm: 50 });

  // ---- transforms against the FK ----
  passes("transforms", () => L.checkTransformsAgainstFk(fkArgs(events)));
  // The 100th joint-state transforms message: one of its link frames moved by 2e-9 m (beyond 1e-9), then
  // rotated by 2e-9 rad.
  const index = events.findIndex((e, i) => e.kind === "transforms" && e.message.transforms.length > 3 && events.slice(0, i).filter((x) => x.kind === "transforms").length > 100);
  const moved = clone(events);
  moved[index].message.transforms[3].translation.y += 2e-9;
  refuses("a link frame 2e-9 m off", /composed from the transforms is .*vpsc-kin links says/, () => L.checkTransformsAgainstFk(fkArgs(moved)));
  const turned = clone(events);
  const q = turned[index].message.transforms[3].rotation;
  const h = 1e-9;  // half of a 2e-9 rad turn about z: q * (0, 0, sin h, cos h)
  [q.x, q.y, q.z, q.w] = [q.x * Math.cos(h) + q.y * Math.sin(h), q.y * Math.cos(h) - q.x * Math.sin(h), q.z * Math.cos(h) + q.w * Math.sin(h), q.w * Math.cos(h) - q.z * Math.sin(h)];
  refuses("a link frame turned by 2e-9 rad", /rotation by [0-9.e-]+; tolerance 1e-9/, () => L.checkTransformsAgainstFk(fkArgs(turned)));
  const lost = events.filter((e, i) => i !== index);
  refuses("a joint state's transforms missing", /joint states have no FrameTransforms with their stamp/, () => L.checkTransformsAgainstFk(fkArgs(lost)));
  const unlinked = clone(events);
  unlinked[index].message.transforms[3].parent_frame_id = "nowhere";
  refuses("a frame cut off from world", /has no path to 'world'/, () => L.checkTransformsAgainstFk(fkArgs(unlinked)));
  const eeMoved = clone(events);
  const eeIndex = eeMoved.findIndex((e) => e.kind === "transforms" && e.message.transforms.some((t) => t.child_frame_id === "ee_goal"));
  eeMoved[eeIndex].message.transforms.find((t) => t.child_frame_id === "ee_goal").translation.z += 1e-9;
  passes("ee_goal", () => L.checkEeGoalTransforms(events));
  refuses("the ee_goal frame 1e-9 m off the goal", /is not the goal's pose/, () => L.checkEeGoalTransforms(eeMoved));

  // ---- the scene ----
  const scene = byTopic.get("vpsc/foxglove/scene")[0];
  passes("scene", () => L.checkScene(scene, args.scene));
  const bigger = clone(scene); bigger.entities[1].cubes[0].size.z += 1e-6;
  refuses("a scene box 1 um taller", /size\.z: the SceneUpdate has/, () => L.checkScene(bigger, args.scene));
  const shifted = clone(scene); shifted.entities[2].cubes[0].pose.position.x += 1e-6;
  refuses("a scene box 1 um off", /position\.x: the SceneUpdate has/, () => L.checkScene(shifted, args.scene));
  const renamed = clone(scene); renamed.entities[0].id = "not_the_table";
  refuses("a renamed scene entity", /missing table, extra not_the_table/, () => L.checkScene(renamed, args.scene));
  const fewer = clone(scene); fewer.entities.pop();
  refuses("a scene object left out", /missing box_wall_right/, () => L.checkScene(fewer, args.scene));
  const framed = clone(scene); framed.entities[0].frame_id = "camera_optical";
  refuses("a scene entity in the wrong frame", /frame 'camera_optical', expected 'world'/, () => L.checkScene(framed, args.scene));

  // ---- the URDF ----
  const urdf = byTopic.get("/robot_description")[0].data;
  passes("URDF", () => L.checkCombinedUrdf(urdf, pair, "URDF"));
  const lastLink = [...urdf.matchAll(/<link name="camera_arm\/([^"]+)"/g)].pop()[1];
  const withoutLink = urdf.replace(new RegExp(`<link name="camera_arm/${lastLink}"(/>|>[\\s\\S]*?</link>)`), "");
  refuses("a URDF without one of the camera arm's links", new RegExp(`missing as 'camera_arm/...': ${lastLink}`), () => L.checkCombinedUrdf(withoutLink, pair, "URDF"));
  refuses("a URDF with a tag left open", /is never closed|closes </, () => L.checkCombinedUrdf(urdf.replace("</robot>", ""), pair, "URDF"));
  refuses("a URDF with unprefixed links", /missing as 'manipulator\/...'/, () => L.checkCombinedUrdf(urdf.replaceAll('"manipulator/', '"'), pair, "URDF"));

  // ---- the camera ----
  const w = 64, hgt = 48;
  const rgba = Buffer.alloc(w * hgt * 4);
  for (let i = 0; i < w * hgt; i++) rgba.set([(i * 7) % 256, (i * 13) % 256, (i % w) * 4, 255], i * 4);
  const image = { format: "jpeg", frame_id: "camera_optical", data: jpeg.encode({ data: rgba, width: w, height: hgt }, 90).data };
  passes("JPEG", () => L.checkJpeg(image, w, hgt, "JPEG"));
  refuses("a JPEG of another size", /the JPEG is 64x48, the camera's image 640x360/, () => L.checkJpeg(image, 640, 360, "JPEG"));
  refuses("a JPEG that is no JPEG", /does not decode/, () => L.checkJpeg({ ...image, data: Uint8Array.from([0xff, 0xd8, 1, 2, 3]) }, w, hgt, "JPEG"));
  const cal = byTopic.get("vpsc/foxglove/camera/calibration")[0];
  const [cw, ch] = [cal.width, cal.height];
  passes("calibration", () => L.checkCalibration(cal, pair, cw, ch, "calibration"));
  const badK = clone(cal); badK.K[0] *= 1.001;
  refuses("a calibration with another focal length", /focal lengths/, () => L.checkCalibration(badK, pair, cw, ch, "calibration"));

  // ---- logs ----
  const status = (level, message, sec) => ({ component_name: "vpsc-solver", header: { stamp: { sec, nanosec: 5 } }, level, message });
  const log = (level, message, sec) => ({ name: "vpsc-solver", timestamp: { sec, nsec: 5 }, level, message });
  const statuses = [status(0, "running", 10), status(0, "running", 11), status(1, "stale goal", 12)];
  passes("logs", () => L.checkLogs(statuses, [log(2, "running", 10), log(3, "stale goal", 12)], true, "logs"));
  refuses("a log with the wrong level", /matches no vpsc\/component_status/, () => L.checkLogs(statuses, [log(4, "stale goal", 12)], false, "logs"));
  refuses("a log per heartbeat", /two consecutive logs/, () => L.checkLogs(statuses, [log(2, "running", 10), log(2, "running", 11)], false, "logs"));
  refuses("a component without a log", /no foxglove::Log from vpsc-solver/, () => L.checkLogs(statuses, [], true, "logs"));

  L.say(`${refused} wrong inputs refused, each naming what is wrong; the right content passed`);
  L.say("OK (the checks can fail)");
}

L.runMain(main);
