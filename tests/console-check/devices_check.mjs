// The console's gamepad and WebXR paths in Debian's Chromium (headless, playwright-core) with stubbed devices
// (stubs.mjs, injected before the page's scripts), against a live graph (tests/integration/console_check.sh):
//   devices_check.mjs --url https://127.0.0.1:PORT --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR
//                     --mapper-params INPUT_MAPPER_YAML
// Checks:
//  1. gamepad (navigator.getGamepads() stubbed, "standard" mapping): RB held + left stick right moves the EE
//     goal along +x of the camera's optical frame in the world (cosine > 0.9); releasing RB holds; LB held +
//     left stick right nudges the camera (vpsc/camera_nudge towards image right); Y toggles exploration
//     (vpsc/mode becomes exploration, and back on the next press); the page names the device "gamepad";
//  2. WebXR (navigator.xr, XRWebGLLayer, makeXRCompatible stubbed): "Enter VR" starts a session on
//     local-floor; squeeze held on the right controller + the controller moving +x in local-floor moves the
//     EE goal along +x optical; releasing the squeeze holds; the left controller's A/X toggles exploration;
//     the session ending while the squeeze is held and the hand moves holds (engaged false, the goal stops).
// Each hold is judged on the recorder's log times (lib.mjs judgeHold): the first engaged=false EE goal within
// the mapper's input_timeout_s + one period (1/rate_hz, both from --mapper-params) + 0.5 s of the page's
// release packet, and the goal still until the next action.
import { mkdirSync } from "node:fs";
import path from "node:path";
import {
  setPrefix, runMain, parseArgs, say, fail, sleep, waitFor, nowNs, launchChromium, openConsole, takeControl, focusPage,
  consoleState, Recorder, judgeMotionTries, judgeHold, mapperHoldBound,
} from "./lib.mjs";
import { gamepadStub, xrStub } from "./stubs.mjs";

setPrefix("devices_check");
const usage = "usage: devices_check.mjs --url URL --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR " +
  "--mapper-params INPUT_MAPPER_YAML";
const spec = {
  url: { required: true }, token: { required: true }, cert: { required: true }, ca: { required: true },
  bag: { required: true }, out: { required: true }, "mapper-params": { required: true }, "run-dir": {}, "console-pid": {},
};

const modeIs = async (page, re) => re.test((await page.textContent("#mode")) || "");

async function main() {
  const args = parseArgs(process.argv.slice(2), spec, usage);
  mkdirSync(args.out, { recursive: true });
  const bound = mapperHoldBound(args["mapper-params"]);
  const recorder = new Recorder(args.bag, path.join(args.out, "devices.mcap"),
    ["vpsc/ee_goal", "vpsc/camera_pose", "vpsc/camera_nudge", "vpsc/mode", "vpsc/operator_input", "vpsc/component_status"]);
  await recorder.start();
  const browser = await launchChromium(args.cert);

  // 1. Gamepad.
  const g = await openConsole(browser, { url: args.url, token: args.token, name: "gamepad operator", initScripts: [gamepadStub] });
  await takeControl(g.page, "gamepad operator");
  await focusPage(g.page);
  const pad = (state) => g.page.evaluate((s) => window.__gamepadStub.set(s), state);
  await pad({ axes: [0.5, 0, 0, 0] });  // input starts: the gamepad becomes the device
  await waitFor(async () => /gamepad/i.test(await g.page.textContent("#device")), 10000, "#device naming the gamepad",
    async () => `#device: '${await g.page.textContent("#device")}'`);
  await pad({ axes: [0, 0, 0, 0] });
  // Three tries, each with its own RB press (lib.mjs judgeMotionTries says why).
  const padMoves = [];
  for (let t = 0; t < 3; t++) {
    await pad({ pressed: { 5: 1 } });  // RB: clutch
    await sleep(250);
    const from = nowNs();
    await pad({ axes: [1, 0, 0, 0] });
    await sleep(600);
    await pad({ axes: [0, 0, 0, 0] });
    padMoves.push({ from, to: nowNs() + 100000000n });
    await sleep(150);
    if (t < 2) { await pad({ pressed: { 5: 0 } }); await sleep(250); }
  }
  await pad({ pressed: { 5: 0 } });
  const padReleased = nowNs();
  await sleep(1200);
  // LB: nudge with the left stick.
  const nudgePressed = nowNs();
  await pad({ pressed: { 4: 1 } });
  await sleep(200);
  const nudge = { from: nowNs() };
  await pad({ axes: [1, 0, 0, 0] });
  await sleep(800);
  nudge.to = nowNs();
  await pad({ axes: [0, 0, 0, 0], pressed: { 4: 0 } });
  await sleep(500);
  // Y: exploration on, then off. Each press is held until it took effect, then released: the page polls the
  // gamepad on its timer, and a busy machine can stall that timer past a short press, which the page then
  // never sees (found at the merge: a 200 ms press was missed) -- a person holds the button until it works.
  await pad({ pressed: { 3: 1 } });
  await waitFor(() => modeIs(g.page, /explor/i), 10000, "#mode showing exploration after Y",
    async () => `#mode: '${await g.page.textContent("#mode")}'`);
  await pad({ pressed: { 3: 0 } });
  await sleep(300);
  const exploredAt = nowNs();
  await pad({ pressed: { 3: 1 } });
  await waitFor(async () => !(await modeIs(g.page, /explor/i)), 15000, "#mode leaving exploration after the second Y",
    async () => `#mode: '${await g.page.textContent("#mode")}'`);
  await pad({ pressed: { 3: 0 } });
  say(`gamepad: Y toggled exploration on and off (#mode '${(await g.page.textContent("#mode")).trim()}')`);
  await g.page.click("#release-control");
  await waitFor(() => g.page.evaluate(() => window.vpscConsole.controlling === false), 10000, "the gamepad operator released control");
  await g.context.close();

  // 2. WebXR.
  const x = await openConsole(browser, { url: args.url, token: args.token, name: "VR operator", initScripts: [xrStub] });
  await takeControl(x.page, "VR operator");
  await focusPage(x.page);
  await waitFor(async () => (await x.page.isVisible("#enter-vr")) && (await x.page.isEnabled("#enter-vr")), 10000,
    "the Enter VR button offered (isSessionSupported resolved true)");
  await x.page.click("#enter-vr");
  await waitFor(() => x.page.evaluate(() => window.__xrStub.session !== null && window.__xrStub.frames > 20), 10000,
    "an XR session running its frame loop", async () => JSON.stringify(await x.page.evaluate(() => ({
      sessions: window.__xrStub.sessions, frames: window.__xrStub.frames }))));
  await waitFor(async () => /vr|xr/i.test(await x.page.textContent("#device")), 10000, "#device naming VR",
    async () => `#device: '${await x.page.textContent("#device")}'`);
  const xr = (hand, state) => x.page.evaluate(([h, s]) => window.__xrStub.set(h, s), [hand, state]);
  const xrMoves = [];
  for (let t = 0; t < 3; t++) {
    await xr("right", { buttons: { 1: 1 } });  // squeeze: clutch
    await sleep(250);
    const from = nowNs();
    await xr("right", { velocity: [0.2, 0, 0] });
    await sleep(600);
    await xr("right", { velocity: [0, 0, 0] });
    xrMoves.push({ from, to: nowNs() + 100000000n });
    await sleep(150);
    if (t < 2) { await xr("right", { buttons: { 1: 0 } }); await sleep(250); }
  }
  await xr("right", { buttons: { 1: 0 } });
  const xrReleased = nowNs();
  await sleep(1200);
  await xr("left", { buttons: { 4: 1 } });  // A/X: exploration, held until it took effect (as Y above)
  await waitFor(() => modeIs(x.page, /explor/i), 10000, "#mode showing exploration after the left controller's A/X");
  await xr("left", { buttons: { 4: 0 } });
  await sleep(300);
  await xr("left", { buttons: { 4: 1 } });
  await waitFor(async () => !(await modeIs(x.page, /explor/i)), 15000, "#mode leaving exploration after the second A/X");
  await xr("left", { buttons: { 4: 0 } });
  say("VR: the left controller's A/X toggled exploration on and off");
  const endPressed = nowNs();
  await xr("right", { buttons: { 1: 1 } });
  await sleep(300);
  await xr("right", { velocity: [0.2, 0, 0] });
  await sleep(400);
  const ended = nowNs();
  await x.page.evaluate(() => window.__xrStub.endSession());
  await sleep(1500);
  const packetsAfterEnd = await x.page.evaluate(() => window.vpscConsole.packetsSent);
  await sleep(500);
  const recordingEnd = nowNs();
  say(`VR session ended; the page's packets: ${packetsAfterEnd} then ${await x.page.evaluate(() => window.vpscConsole.packetsSent)} 0.5 s later`);
  await recorder.stop();

  const eeGoals = recorder.rows("vpsc/ee_goal");
  const cameraPoses = recorder.rows("vpsc/camera_pose");
  const statuses = recorder.rows("vpsc/component_status");
  const inputs = recorder.rows("vpsc/operator_input");
  judgeMotionTries({ what: "gamepad RB + left stick right (+x optical)", eeGoals, cameraPoses, windows: padMoves, opticalAxis: [1, 0, 0], statuses });
  const holds = [judgeHold({ what: "gamepad RB released", eeGoals, inputs, atNs: padReleased, untilNs: nudgePressed, bound })];
  const nudges = recorder.rows("vpsc/camera_nudge").filter((r) => r.log_time_ns >= nudge.from && r.log_time_ns <= nudge.to + 200000000n);
  const strongest = nudges.reduce((m, r) => (Math.hypot(r["direction.x"], r["direction.y"], r["direction.z"]) >
    Math.hypot(m["direction.x"], m["direction.y"], m["direction.z"]) ? r : m), { "direction.x": 0, "direction.y": 0, "direction.z": 0 });
  const n = Math.hypot(strongest["direction.x"], strongest["direction.y"], strongest["direction.z"]);
  say(`gamepad LB + left stick right: strongest nudge (${["x", "y", "z"].map((k) => strongest[`direction.${k}`].toFixed(2)).join(", ")}) optical (${nudges.length} nudges)`);
  if (!(n > 0.2 && strongest["direction.x"] / n > 0.9)) fail("gamepad LB + left stick right: no camera nudge towards image right (+x optical) above 0.2 of full scale");
  const modes = recorder.rows("vpsc/mode");
  if (!modes.some((r) => /EXPLORATION/.test(r.mode) && r.log_time_ns <= exploredAt + 1000000000n)) {
    fail(`gamepad Y: vpsc/mode never became exploration (modes recorded: ${[...new Set(modes.map((r) => r.mode))].join(", ")})`);
  }
  judgeMotionTries({ what: "VR squeeze + right controller +x in local-floor (+x optical)", eeGoals, cameraPoses, windows: xrMoves, opticalAxis: [1, 0, 0], statuses });
  holds.push(judgeHold({ what: "VR squeeze released", eeGoals, inputs, atNs: xrReleased, untilNs: endPressed, bound }));
  holds.push(judgeHold({ what: "VR session ended while moving", eeGoals, inputs, atNs: ended, untilNs: recordingEnd, bound }));
  say(`hold times on the recorder's clock from the release packet (ms; RB, squeeze, session end): ` +
    `${holds.map((t) => (t.holdS * 1000).toFixed(0)).join(", ")}, bound ${bound.text}`);
  const errors = (x.page.vpscErrors || []).filter((e) => !/favicon/.test(e));
  if (errors.length) fail(`the page reported errors: ${errors.join(" | ")}`);
  say("every check passed");
}

runMain(main);
