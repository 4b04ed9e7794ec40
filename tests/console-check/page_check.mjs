// The console's page in Debian's Chromium (headless, playwright-core), against a live graph
// (tests/integration/console_check.sh starts it):
//   page_check.mjs --url https://127.0.0.1:PORT --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR
//                  --mapper-params INPUT_MAPPER_YAML [--save-screenshot FILE.png]
// Checks, in order:
//  1. without the token: GET / and /console.js answer 401 (the body names the URL to open), a wrong token too;
//     Chromium opening the page without it shows no view (#view absent);
//  2. with the token: the page loads, its socket opens, camera frames arrive (window.vpscConsole.framesShown
//     grows) and the status overlay fills in;
//  3. a second operator (another browser context) cannot take control while the first holds it and is told
//     who has it;
//  4. keyboard, control held: Space held + D / W / E moves the EE goal (vpsc/ee_goal, recorded with vpsc-bag)
//     along +x / +z / -y of the camera's optical frame in the world (vpsc/camera_pose at that time; cosine >
//     0.9); a screenshot of #view changes as the arm camera moves;
//  5. releasing Space, a window blur and the tab hidden each make the mapper hold (engaged false, the goal
//     stops), judged on the recorder's log times: the first engaged=false EE goal within the mapper's
//     input_timeout_s + one period (1/rate_hz, both from --mapper-params) + 0.5 s of the page's release
//     packet, and the goal still until the next clutch press (lib.mjs judgeHold; the times are printed);
//     after the blur the page sends nothing;
//  6. closing the tab: the mapper holds within the same bound of the last clutch-held sample (the page's
//     release on close, or at the latest the mapper's input timeout) and control is free: the second
//     operator takes it;
// --save-screenshot writes the page during the demo with control held (docs/images/console.png).
import { mkdirSync } from "node:fs";
import path from "node:path";
import {
  setPrefix, runMain, parseArgs, say, fail, sleep, waitFor, nowNs, httpsGet, launchChromium, openConsole,
  takeControl, focusPage, consoleState, Recorder, judgeMotionTries, judgeHold, mapperHoldBound,
} from "./lib.mjs";

setPrefix("page_check");
const usage = "usage: page_check.mjs --url URL --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR " +
  "--mapper-params INPUT_MAPPER_YAML [--save-screenshot FILE]";
const spec = {
  url: { required: true }, token: { required: true }, cert: { required: true }, ca: { required: true },
  bag: { required: true }, out: { required: true }, "mapper-params": { required: true },
  "save-screenshot": {}, "run-dir": {}, "console-pid": {},
};

/// Holds `keys` (with the clutch, Space, already down) for `ms`; returns [pressNs, releaseNs].
async function hold(page, key, ms) {
  const from = nowNs();
  await page.keyboard.down(key);
  await sleep(ms);
  await page.keyboard.up(key);
  return [from, nowNs()];
}

async function main() {
  const args = parseArgs(process.argv.slice(2), spec, usage);
  mkdirSync(args.out, { recursive: true });
  const bound = mapperHoldBound(args["mapper-params"]);

  // 1. The token.
  for (const [what, p] of [["GET /", "/"], ["GET /console.js", "/console.js"], ["GET / with a wrong token", `/?token=${"0".repeat(32)}`]]) {
    const r = await httpsGet(`${args.url}${p}`, { ca: args.ca });
    if (r.status !== 401) fail(`${what} without the right token answered ${r.status}, expected 401`);
    if (!/token=/.test(r.body)) fail(`${what}: the 401 body does not say to open the URL with ?token=...: '${r.body.slice(0, 200)}'`);
  }
  const ok = await httpsGet(`${args.url}/?token=${args.token}`, { ca: args.ca });
  if (ok.status !== 200) fail(`GET /?token=(the token) answered ${ok.status}, expected 200`);
  const cookie = ok.headers["set-cookie"] ? ok.headers["set-cookie"].join("; ") : "";
  for (const attr of ["vpsc_console_token=", "Secure", "HttpOnly", "SameSite=Strict"]) {
    if (!cookie.includes(attr)) fail(`the page's Set-Cookie '${cookie}' lacks ${attr}`);
  }
  say("GET /, /console.js and a wrong token: 401 naming the URL to open; with the token: 200 and the cookie");

  const recorder = new Recorder(args.bag, path.join(args.out, "page.mcap"),
    ["vpsc/ee_goal", "vpsc/camera_pose", "vpsc/operator_input", "vpsc/mode", "vpsc/component_status"]);
  await recorder.start();

  const browser = await launchChromium(args.cert);
  {
    const context = await browser.newContext();
    const page = await context.newPage();
    const r = await page.goto(`${args.url}/`, { timeout: 30000 });
    if (r.status() !== 401) fail(`Chromium opening ${args.url}/ without the token got ${r.status()}, expected 401`);
    if (await page.locator("#view").count()) fail("the page without the token shows a view (#view)");
    await context.close();
    say("Chromium without the token: 401 and no view");
  }

  // 2. Frames and status.
  const a = await openConsole(browser, { url: args.url, token: args.token, name: "operator A" });
  const framesAt = async (p) => p.evaluate(() => window.vpscConsole.framesShown);
  const f0 = await framesAt(a.page);
  // (A few: the renderer runs at a lower priority than the graph, and beside two busy processes it can fall
  // to a frame every few seconds.)
  await waitFor(async () => (await framesAt(a.page)) >= f0 + 3, 60000, "3 more camera frames shown",
    async () => JSON.stringify(await consoleState(a.page)));
  if ((await a.page.url()).includes("token=")) fail(`the address bar still shows the token: ${a.page.url()}`);
  await waitFor(async () => (await a.page.textContent("#mode")).trim() && (await a.page.textContent("#gate")).trim(),
    10000, "the overlay's mode and gate filled in");
  say(`frames arrive (${await framesAt(a.page)} shown); overlay: mode '${(await a.page.textContent("#mode")).trim()}', ` +
    `gate '${(await a.page.textContent("#gate")).trim()}'; the token is gone from the address bar`);

  // 3. A second operator while the first holds control.
  await takeControl(a.page, "operator A");
  const b = await openConsole(browser, { url: args.url, token: args.token, name: "operator B" });
  await b.page.click("#take-control");
  await waitFor(async () => /operator A/.test(await b.page.textContent("#control-holder")), 10000,
    "operator B told that operator A holds control", async () => `#control-holder: '${await b.page.textContent("#control-holder")}'`);
  await sleep(500);  // a wrongly granted control would arrive by now
  if (await b.page.evaluate(() => window.vpscConsole.controlling)) fail("operator B took control while operator A held it");
  if (!(await a.page.evaluate(() => window.vpscConsole.controlling))) fail("operator A lost control to operator B's request");
  say(`operator B cannot take control; it reads '${(await b.page.textContent("#control-holder")).trim()}'`);

  // 4. Keyboard: the camera-relative directions, and the view changing as the camera moves.
  await focusPage(a.page);
  const view = a.page.locator("#view");
  const shot0 = await view.screenshot();
  await sleep(1000);
  const shot1 = await view.screenshot();
  say(`two screenshots of #view 1 s apart before any motion are ${shot0.equals(shot1) ? "identical" : "different (the auto mode moves the camera)"}`);
  // The picture for the docs: control held, the clutch held after a short move right, the arm caught up.
  // (A few tries: the picture is taken when the overlay says "engaged"; a stalled input timer costs a try.)
  if (args["save-screenshot"]) {
    let engaged = false;
    for (let t = 0; t < 5 && !engaged; t++) {
      await a.page.keyboard.down("Space");
      await sleep(250);
      await hold(a.page, "KeyD", 300);
      const end = Date.now() + 3000;
      while (Date.now() < end && !(engaged = /^Input: engaged/.test((await a.page.textContent("#input-link")).trim()))) await sleep(100);
      if (engaged) await a.page.screenshot({ path: args["save-screenshot"] });
      await a.page.keyboard.up("Space");
      await sleep(250);
    }
    say(`the console with control ${engaged ? "and the clutch held (engaged) " : "held (the mapper never said engaged: not saved) "}` +
      `${engaged ? `saved to ${args["save-screenshot"]}` : ""}`);
  }
  // Each direction in three tries, each with its own clutch press (a try the browser's stalled timer turned
  // into a mapper timeout only costs that try: lib.mjs judgeMotionTries).
  const motions = [];
  for (const [key, axis, what] of [["KeyD", [1, 0, 0], "D (image right, +x optical)"],
    ["KeyW", [0, 0, 1], "W (away from the camera, +z optical)"], ["KeyE", [0, -1, 0], "E (image up, -y optical)"]]) {
    const windows = [];
    for (let t = 0; t < 3; t++) {
      await a.page.keyboard.down("Space");
      await sleep(250);
      const [from, to] = await hold(a.page, key, 600);
      windows.push({ from, to: to + 100000000n });
      await a.page.keyboard.up("Space");
      await sleep(250);
    }
    motions.push({ what, windows, axis });
  }
  await a.page.keyboard.down("Space");
  await sleep(250);
  await a.page.keyboard.down("KeyD");
  await sleep(400);
  const released = nowNs();
  await a.page.keyboard.up("Space");
  await a.page.keyboard.up("KeyD");
  await sleep(1200);  // the goal must stay still for 1 s after the release (judged below) before the next press
  const framesAfterMotion = await framesAt(a.page);
  await waitFor(async () => (await framesAt(a.page)) >= framesAfterMotion + 1 && !(await view.screenshot()).equals(shot1), 60000,
    "a screenshot of #view different from the one before the arm camera moved, after a frame since the motion");
  say("the screenshot of #view changed as the arm camera moved");

  // 5. Blur and hidden: the page releases and then sends nothing.
  const stopWith = async (what, act) => {
    const pressed = nowNs();
    await a.page.keyboard.down("Space");
    await sleep(300);
    await a.page.keyboard.down("KeyD");
    await sleep(400);
    const at = nowNs();
    await a.page.evaluate(act);
    await sleep(1500);
    await a.page.keyboard.up("KeyD");
    await a.page.keyboard.up("Space");
    return { what, at, pressed };
  };
  const blur = await stopWith("window blur", () => window.dispatchEvent(new Event("blur")));
  await a.page.evaluate(() => window.dispatchEvent(new Event("focus")));
  await sleep(300);
  const hidden = await stopWith("tab hidden", () => {
    Object.defineProperty(document, "visibilityState", { configurable: true, get: () => "hidden" });
    Object.defineProperty(document, "hidden", { configurable: true, get: () => true });
    document.dispatchEvent(new Event("visibilitychange"));
  });
  await a.page.evaluate(() => {
    Object.defineProperty(document, "visibilityState", { configurable: true, get: () => "visible" });
    Object.defineProperty(document, "hidden", { configurable: true, get: () => false });
    document.dispatchEvent(new Event("visibilitychange"));
  });
  await sleep(300);

  // 6. Closing the tab while moving.
  const closePressed = nowNs();
  await a.page.keyboard.down("Space");
  await sleep(300);
  await a.page.keyboard.down("KeyD");
  await sleep(400);
  const closed = { what: "tab closed", at: nowNs() };
  await a.page.close();
  await waitFor(async () => !/operator A/.test(await b.page.textContent("#control-holder")), 10000, "control free after operator A's tab closed",
    async () => `#control-holder: '${await b.page.textContent("#control-holder")}'`);
  await takeControl(b.page, "operator B after operator A's tab closed");
  say("operator A's tab closed: control is free and operator B takes it");
  await sleep(1500);
  const recordingEnd = nowNs();
  await recorder.stop();

  // The recording judged.
  const eeGoals = recorder.rows("vpsc/ee_goal");
  const cameraPoses = recorder.rows("vpsc/camera_pose");
  const inputs = recorder.rows("vpsc/operator_input");
  const statuses = recorder.rows("vpsc/component_status");
  if (!eeGoals.length || !cameraPoses.length) fail(`the recording has ${eeGoals.length} EE goals and ${cameraPoses.length} camera poses`);
  if (eeGoals[0].log_time_ns > motions[0].windows[0].from) fail("the recorder saw its first EE goal only after the first key press");
  for (const m of motions) judgeMotionTries({ what: `keyboard ${m.what}`, eeGoals, cameraPoses, windows: m.windows, opticalAxis: m.axis, statuses, inputs });
  const times = [];
  times.push(judgeHold({ what: "Space released", eeGoals, inputs, atNs: released, untilNs: blur.pressed, bound }));
  for (const [s, untilNs] of [[blur, hidden.pressed], [hidden, closePressed]]) {
    times.push(judgeHold({ what: s.what, eeGoals, inputs, atNs: s.at, untilNs, bound }));
    const late = inputs.filter((r) => r.log_time_ns > s.at + 300000000n && r.log_time_ns < s.at + 1400000000n);
    if (late.length) fail(`${s.what}: the page sent ${late.length} operator-input packets 0.3-1.4 s after it (expected one release, then nothing)`);
  }
  times.push(judgeHold({ what: closed.what, eeGoals, inputs, atNs: closed.at, untilNs: recordingEnd, bound, reference: "last" }));
  say(`hold times on the recorder's clock (ms; release, blur, hidden: from the release packet; close: from the last ` +
    `clutch-held sample): ${times.map((t) => (t.holdS * 1000).toFixed(0)).join(", ")}, bound ${bound.text}; ` +
    `the page's delay to that packet: ${times.map((t) => (t.pageS * 1000).toFixed(0)).join(", ")} ms`);
  const errors = (b.page.vpscErrors || []).filter((e) => !/favicon/.test(e));
  if (errors.length) fail(`the page reported errors: ${errors.join(" | ")}`);
  say("every check passed");
}

runMain(main);
