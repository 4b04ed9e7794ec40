// What the console checks share (page_check.mjs, devices_check.mjs, gate_check.mjs, hostile_check.mjs,
// bench.mjs): reporting and waiting, Debian's Chromium launched headless through playwright-core trusting
// exactly the test's certificate, the page opened with its token, the graph's topics recorded with
// `vpsc-bag record` and read back with `vpsc-bag export --csv`, the camera-relative direction checks, and an
// operator-input packet encoder written here from solver/formats/operator_packet.hpp (not the page's
// packet.js: the checks must not share the code they check).
//
// Node 18 is enough (a fresh Debian 12 has 18): nothing newer is used.
import { spawn, execFileSync } from "node:child_process";
import { createHash, X509Certificate } from "node:crypto";
import { readFileSync } from "node:fs";
import https from "node:https";
import { chromium } from "playwright-core";

// ---- reporting, the command line, waiting: shared with the other Node checks ----------------------------------

import { setPrefix, CheckFailure, UsageError, fail, say, atCleanup, runMain, parseArgs, sleep, waitFor }
  from "../tools/check_support.mjs";
export { setPrefix, CheckFailure, UsageError, fail, say, atCleanup, runMain, parseArgs, sleep, waitFor };

/// The wall clock in ns since the Unix epoch, as vpsc-bag's log_time_ns (the same machine's clock).
export const nowNs = () => BigInt(Date.now()) * 1000000n;

// ---- the console's address, token and certificate ---------------------------------------------------------------

/// base64(SHA-256(SubjectPublicKeyInfo DER)) of the PEM certificate: what Chromium's
/// --ignore-certificate-errors-spki-list takes, so that it trusts exactly this certificate (and no other).
export function spkiHash(certPem) {
  const der = new X509Certificate(readFileSync(certPem)).publicKey.export({ type: "spki", format: "der" });
  return createHash("sha256").update(der).digest("base64");
}

/// An HTTPS GET with Node (the CA given: the project's own), for the checks of the HTTP answers themselves.
export function httpsGet(url, { ca, headers = {}, method = "GET", timeoutMs = 10000 } = {}) {
  return new Promise((resolve, reject) => {
    const req = https.request(url, { method, ca: readFileSync(ca), headers, timeout: timeoutMs }, (res) => {
      const chunks = [];
      res.on("data", (c) => chunks.push(c));
      res.on("end", () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks).toString() }));
    });
    req.on("timeout", () => req.destroy(new Error(`no answer from ${url} within ${timeoutMs / 1000} s`)));
    req.on("error", reject);
    req.end();
  });
}

// ---- Chromium -------------------------------------------------------------------------------------------------

export const chromiumPath = "/usr/bin/chromium";
/// Debian's Chromium, headless, trusting only the console's certificate (by its SPKI hash). WebGL through
/// SwiftShader (no GPU in a test machine) for the page's WebXR path.
export async function launchChromium(certPem) {
  const args = [`--ignore-certificate-errors-spki-list=${spkiHash(certPem)}`,
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    // Timers and frames of a page in the background must not be throttled: the checks watch several pages.
    "--disable-background-timer-throttling", "--disable-renderer-backgrounding", "--disable-backgrounding-occluded-windows"];
  // Chromium refuses to run as root with its sandbox (containers, CI).
  if (process.getuid && process.getuid() === 0) args.push("--no-sandbox");
  const browser = await chromium.launch({ executablePath: chromiumPath, headless: true, args, timeout: 60000 });
  atCleanup(() => browser.close());
  return browser;
}

/// Opens the console's page with the token in a new context (its own cookies: another operator) and waits
/// until its socket is open and the first status has arrived. `initScripts`: functions or {content} run
/// before the page's own scripts (the gamepad and WebXR stubs). Returns {context, page}.
export async function openConsole(browser, { url, token, name, initScripts = [], viewport = { width: 1280, height: 800 } }) {
  const context = await browser.newContext({ viewport });
  for (const s of initScripts) await context.addInitScript(s);
  const page = await context.newPage();
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(e.message));
  page.on("console", (m) => { if (m.type() === "error") pageErrors.push(m.text()); });
  page.vpscErrors = pageErrors;
  const response = await page.goto(`${url}/?token=${token}`, { waitUntil: "load", timeout: 30000 });
  if (response.status() !== 200) fail(`${name}: GET /?token=... answered ${response.status()}, expected 200`);
  await waitFor(() => page.evaluate(() => !!(window.vpscConsole && window.vpscConsole.socketState === "open" &&
    window.vpscConsole.status)), 30000, `${name}: the page's socket open and a status received`,
    async () => `window.vpscConsole = ${JSON.stringify(await consoleState(page))}; page errors: ${pageErrors.join(" | ")}`);
  if (name) {
    await page.fill("#operator-name", name).catch(() => {});
    await page.locator("#operator-name").dispatchEvent("change").catch(() => {});
  }
  return { context, page };
}

/// window.vpscConsole without the long arrays (for messages).
export async function consoleState(page) {
  return page.evaluate(() => {
    const c = window.vpscConsole;
    if (!c) return null;
    const { frameAgesMs, status, ...rest } = c;
    return { ...rest, frameAges: frameAgesMs ? frameAgesMs.length : null, statusConsole: status ? status.console : null };
  });
}

/// Brings the page to the front with nothing focused in it (the operator-name field would take the keys):
/// the keys then go to the page's own handlers, as when the operator clicks into the view.
export async function focusPage(page) {
  await page.bringToFront();
  await page.evaluate(() => { if (document.activeElement && document.activeElement !== document.body) document.activeElement.blur(); });
}

/// Clicks #take-control and waits until the page says it holds control (window.vpscConsole.controlling).
export async function takeControl(page, who) {
  await page.click("#take-control");
  await waitFor(() => page.evaluate(() => window.vpscConsole.controlling === true), 10000, `${who}: control taken`,
    async () => `#control-holder says '${await page.textContent("#control-holder")}'`);
}

// ---- recordings ---------------------------------------------------------------------------------------------------

/// `vpsc-bag record --topics ...` into FILE, started now; stop() ends it (SIGINT: the file is finished) and
/// rows(topic) reads a topic back with `vpsc-bag export --csv` as objects (numbers where the column is one).
export class Recorder {
  constructor(bagBinary, file, topics) {
    this.bag = bagBinary; this.file = file; this.topics = topics; this.log = "";
  }
  async start() {
    this.proc = spawn(this.bag, ["record", "-o", this.file, "--topics", this.topics.join(",")],
      { stdio: ["ignore", "pipe", "pipe"] });
    this.exited = new Promise((r) => this.proc.on("exit", (code, signal) => r({ code, signal })));
    this.proc.stdout.on("data", (d) => { this.log += d; });
    this.proc.stderr.on("data", (d) => { this.log += d; });
    atCleanup(() => this.stop());
    await waitFor(() => /recording to /.test(this.log) || this.proc.exitCode !== null, 30000, `vpsc-bag record started`, () => this.log);
    if (this.proc.exitCode !== null) fail(`vpsc-bag record exited: ${this.log}`);
  }
  async stop() {
    if (!this.proc || this.stopped) return;
    this.stopped = true;
    this.proc.kill("SIGINT");
    const r = await Promise.race([this.exited, sleep(20000).then(() => null)]);
    if (!r) { this.proc.kill("SIGKILL"); fail(`vpsc-bag record did not stop within 20 s of SIGINT: ${this.log}`); }
  }
  rows(topic) {
    const csv = execFileSync(this.bag, ["export", this.file, "--topic", topic, "--csv"], { maxBuffer: 1 << 28 }).toString();
    return parseCsv(csv);
  }
}

/// One CSV line into cells (RFC 4180 quoting: "a, b" and "" inside quotes).
function csvCells(line) {
  const cells = [];
  let cell = "", quoted = false;
  for (let i = 0; i < line.length; i++) {
    const ch = line[i];
    if (quoted) {
      if (ch === '"' && line[i + 1] === '"') { cell += '"'; i++; } else if (ch === '"') quoted = false; else cell += ch;
    } else if (ch === '"') quoted = true;
    else if (ch === ",") { cells.push(cell); cell = ""; } else cell += ch;
  }
  cells.push(cell);
  return cells;
}
/// CSV with a header line into objects; a column that parses as a number is one, except log/publish times
/// (kept as BigInt: ns since the epoch do not fit a double exactly).
export function parseCsv(text) {
  const lines = text.split("\n").filter((l) => l.length);
  if (!lines.length) return [];
  const names = csvCells(lines[0]);
  return lines.slice(1).map((line) => {
    const cells = csvCells(line);
    const row = {};
    names.forEach((n, i) => {
      const v = cells[i];
      if (n === "log_time_ns" || n === "publish_time_ns") row[n] = BigInt(v);
      else row[n] = v !== "" && v !== undefined && Number.isFinite(Number(v)) ? Number(v) : v;
    });
    return row;
  });
}

/// The input mapper's status messages (vpsc/component_status rows) between fromNs and toNs, distinct, for a
/// failure's message: why the mapper did not engage or follow.
export function mapperSays(statuses, fromNs, toNs) {
  if (!statuses) return "";
  const m = [...new Set(statuses.filter((r) => r.component_name === "vpsc-input-mapper" && r.log_time_ns >= fromNs &&
    r.log_time_ns <= toNs + 500000000n).map((r) => `${r.level}: ${r.message}`))];
  return m.length ? ` (vpsc-input-mapper said: ${m.join(" | ")})` : "";
}

// ---- geometry: the camera-relative directions ---------------------------------------------------------------------

/// Rotation matrix (rows) of a unit quaternion {x, y, z, w}.
export function quatToMat({ x, y, z, w }) {
  return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]];
}
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const norm = (a) => Math.sqrt(dot(a, a));
const pose = (r, p) => ({
  position: [r[`${p}position.x`], r[`${p}position.y`], r[`${p}position.z`]],
  orientation: { x: r[`${p}orientation.x`], y: r[`${p}orientation.y`], z: r[`${p}orientation.z`], w: r[`${p}orientation.w`] },
});
const within = (rows, fromNs, toNs) => rows.filter((r) => r.log_time_ns >= fromNs && r.log_time_ns <= toNs);

/// Judges one motion: the EE goals (vpsc/ee_goal rows) engaged within [fromNs, toNs] must move by at least
/// minMetres, in the direction of the camera's optical axis `opticalAxis` ([1,0,0] = image right, [0,0,1] =
/// away from the camera, [0,-1,0] = image up) in the world at that time (vpsc/camera_pose rows: the camera's
/// orientation at the middle of the motion), cosine > minCosine. `statuses` (vpsc/component_status rows,
/// optional): the mapper's messages then, in a failure's message. Returns {ok, moved (enough engaged motion
/// to judge), why, cosine, metres}.
export function motionVerdict({ what, eeGoals, cameraPoses, fromNs, toNs, opticalAxis, minMetres = 0.02, minCosine = 0.9, statuses = null }) {
  const goals = within(eeGoals, fromNs, toNs).filter((r) => r.engaged === 1);
  const why = () => mapperSays(statuses, fromNs, toNs);
  if (goals.length < 5) return { ok: false, moved: false, why: `${what}: ${goals.length} engaged EE goals between the key press and release (expected many: the clutch held)${why()}` };
  const a = pose(goals[0], "pose.").position, b = pose(goals[goals.length - 1], "pose.").position;
  const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
  const metres = norm(d);
  if (metres < minMetres) return { ok: false, moved: false, why: `${what}: the EE goal moved ${metres.toFixed(4)} m, expected at least ${minMetres} m${why()}` };
  const mid = (fromNs + toNs) / 2n;
  const cams = within(cameraPoses, fromNs, toNs);
  if (!cams.length) return { ok: false, moved: true, why: `${what}: no vpsc/camera_pose between the key press and release` };
  const gap = (r) => (r.log_time_ns > mid ? r.log_time_ns - mid : mid - r.log_time_ns);
  const cam = cams.reduce((best, r) => (gap(r) < gap(best) ? r : best));
  const R = quatToMat(pose(cam, "pose.").orientation);
  const axisWorld = [0, 1, 2].map((i) => dot(R[i], opticalAxis));
  const cosine = dot(d, axisWorld) / (metres * norm(axisWorld));
  const fmt = (v) => `(${v.map((x) => x.toFixed(3)).join(", ")})`;
  const text = `${what}: the EE goal moved ${metres.toFixed(3)} m along ${fmt(d.map((x) => x / metres))}; ` +
    `optical ${fmt(opticalAxis)} in the world ${fmt(axisWorld)}: cosine ${cosine.toFixed(3)} (${goals.length} goals)`;
  if (!(cosine > minCosine)) return { ok: false, moved: true, why: `${text}, expected > ${minCosine}${why()}`, cosine, metres };
  return { ok: true, moved: true, why: text, cosine, metres };
}
/// motionVerdict, failing the check unless it is ok.
export function judgeMotion(args) {
  const v = motionVerdict(args);
  if (!v.ok) fail(v.why);
  say(v.why);
  return v;
}
/// Several tries of one motion (`windows`: [{from, to}]): every try in which the goal moved must be in the
/// right direction, and at least one must have moved. A try without motion is only reported: on a busy
/// machine the browser's input timer can stall beyond the mapper's 0.25 s timeout, and the mapper then holds
/// and wants a fresh clutch press (as it must) -- the direction is what is judged here, never the timing.
/// `inputs` (vpsc/operator_input rows, optional): each try's longest gap between two samples is reported.
export function judgeMotionTries({ what, windows, inputs = null, ...rest }) {
  const verdicts = windows.map((w, i) => motionVerdict({ ...rest, what: `${what}, try ${i + 1}`, fromNs: w.from, toNs: w.to }));
  verdicts.forEach((v, i) => {
    if (v.moved && !v.ok) fail(v.why);
    let gap = "";
    if (inputs) {
      const t = inputs.filter((r) => r.log_time_ns >= windows[i].from && r.log_time_ns <= windows[i].to).map((r) => r.log_time_ns);
      let longest = 0n;
      for (let k = 1; k < t.length; k++) if (t[k] - t[k - 1] > longest) longest = t[k] - t[k - 1];
      gap = `; ${t.length} operator inputs, the longest gap ${(Number(longest) / 1e6).toFixed(0)} ms`;
    }
    say(v.ok ? `${v.why}${gap}` : `${v.why}${gap}: not judged (no motion in this try)`);
  });
  if (!verdicts.some((v) => v.ok)) fail(`${what}: the EE goal did not move in any of ${windows.length} tries: ${verdicts.map((v) => v.why).join(" // ")}`);
}

/// The input mapper's hold bound, read from its parameter file (params/nodes/input-mapper.yaml, the one the
/// graph runs with): after the last operator input that engages it, the mapper must say engaged=false within
/// input_timeout_s (its timeout, when no further sample comes) + one mapper period (1/rate_hz: it republishes
/// the held goal that often) + marginS. The margin is for a busy machine: both times judged are the
/// recorder's log times (one process, one clock), so a scheduling delay of the recorder hits both, and only
/// the mapper's and the DDS delivery's own delays count against it. Returns {timeoutS, periodS, marginS,
/// limitS, text}; fails naming the field when the file lacks a valid value.
export function mapperHoldBound(paramsFile, marginS = 0.5) {
  let text;
  try { text = readFileSync(paramsFile, "utf8"); } catch (e) { fail(`the mapper's parameters ${paramsFile}: ${e.message}`); }
  const top = (key) => {
    const m = text.match(new RegExp(`^${key}:[ \\t]*([^#\\s]+)`, "m"));
    if (!m) fail(`${paramsFile}: no top-level '${key}:' (the hold bound needs it)`);
    const v = Number(m[1]);
    if (!(Number.isFinite(v) && v > 0)) fail(`${paramsFile}: ${key} '${m[1]}' is not a positive number`);
    return v;
  };
  const timeoutS = top("input_timeout_s"), periodS = 1 / top("rate_hz");
  const limitS = timeoutS + periodS + marginS;
  return { timeoutS, periodS, marginS, limitS,
    text: `${(limitS * 1000).toFixed(0)} ms = input_timeout_s ${(timeoutS * 1000).toFixed(0)} ms + one period ` +
      `${(periodS * 1000).toFixed(0)} ms + margin ${(marginS * 1000).toFixed(0)} ms` };
}

/// The clutch (controller 0 = the right hand = the manipulator, button bit 0) of a vpsc/operator_input row.
function clutchHeld(row) {
  const v = row["controllers[0].buttons"];
  if (typeof v !== "number") fail(`a vpsc/operator_input row has no numeric controllers[0].buttons column: ${Object.keys(row).join(", ")}`);
  return (v & 1) === 1;
}

/// Judges one hold on the recorder's own log times (vpsc-bag record: one clock for inputs and goals).
/// The event (the test acted at atNs; the next action, or the end of the recording, at untilNs): the last
/// vpsc/operator_input sample with the clutch held before untilNs (at most 2 s before atNs: the clutch was
/// held up to the event) is the input's end; the reference is, with `reference` "release" (a key or button
/// released, a blur, the tab hidden, the XR session ended), the page's release packet (the first sample after
/// it, clutch released; it must exist), or with "last" (the tab closed: nothing more comes) that last sample
/// itself. The first vpsc/ee_goal with engaged false at or after the reference must come within
/// bound.limitS (mapperHoldBound), and no goal after it up to untilNs may be engaged or move (1e-9 m).
/// The reference itself must come within pageLimitS of atNs: the browser's and the console's delay, which a
/// loaded machine stretches (printed; the bound only catches a page that goes on sending the clutch held).
/// Returns {holdS (reference -> hold), pageS (atNs -> reference)}.
export function judgeHold({ what, eeGoals, inputs, atNs, untilNs, bound, reference = "release", pageLimitS = 2 }) {
  if (!(untilNs > atNs)) fail(`${what}: the judged window ends (${untilNs}) before the event (${atNs})`);
  const ms = (ns) => (Number(ns) / 1e6).toFixed(0);
  const before = inputs.filter((r) => r.log_time_ns <= untilNs);
  let last = -1;
  for (let i = before.length - 1; i >= 0; i--) if (clutchHeld(before[i])) { last = i; break; }
  if (last < 0 || before[last].log_time_ns < atNs - 2000000000n) {
    fail(`${what}: no vpsc/operator_input with the clutch held in the 2 s before it (${before.length} samples before the window's end)`);
  }
  let ref = before[last];
  if (reference === "release") {
    ref = before[last + 1];
    if (!ref) fail(`${what}: no release packet (a sample with the clutch released) after the last clutch-held sample ` +
      `(${ms(before[last].log_time_ns - atNs)} ms after it) and before the next action`);
  } else if (reference !== "last") fail(`judgeHold: reference '${reference}' is not "release" or "last"`);
  const refWhat = reference === "release" ? "the release packet" : "the last clutch-held sample";
  const first = eeGoals.find((r) => r.log_time_ns >= ref.log_time_ns && r.engaged === 0);
  if (!first || first.log_time_ns > untilNs) fail(`${what}: no EE goal with engaged false after ${refWhat} before the next action`);
  const holdS = Number(first.log_time_ns - ref.log_time_ns) / 1e9;
  const pageS = Number(ref.log_time_ns - atNs) / 1e9;
  say(`${what}: ${refWhat} recorded ${(pageS * 1000).toFixed(0)} ms after it; the mapper held (engaged false) ` +
    `${(holdS * 1000).toFixed(0)} ms after that (bound ${bound.text})`);
  if (!(pageS <= pageLimitS)) fail(`${what}: ${refWhat} came ${(pageS * 1000).toFixed(0)} ms after it, expected within ${pageLimitS} s`);
  if (!(holdS <= bound.limitS)) {
    fail(`${what}: the mapper held ${(holdS * 1000).toFixed(0)} ms after ${refWhat}, expected within ${bound.text}`);
  }
  const p = pose(first, "pose.").position;
  const later = eeGoals.filter((r) => r.log_time_ns > first.log_time_ns && r.log_time_ns <= untilNs);
  for (const r of later) {
    const q = pose(r, "pose.").position;
    const moved = norm([q[0] - p[0], q[1] - p[1], q[2] - p[2]]);
    if (r.engaged !== 0 || moved > 1e-9) {
      fail(`${what}: ${ms(r.log_time_ns - first.log_time_ns)} ms after the hold an EE goal ${r.engaged ? "engaged" : `moved ${moved} m`}`);
    }
  }
  say(`${what}: the goal stayed still for ${ms(untilNs - first.log_time_ns)} ms after the hold (${later.length} goals)`);
  return { holdS, pageS };
}

// ---- the operator-input packet (solver/formats/operator_packet.hpp, version 1) -----------------------------------

const crcTable = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();
/// CRC-32 (IEEE, as zlib's crc32).
export function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
/// The 156-byte packet: `controllers` two of {valid, buttons, position [x,y,z] m, orientation [x,y,z,w]},
/// tracking frame; `senderTimeNs` BigInt.
export function encodePacket({ sequence, senderTimeNs = nowNs(), controllers }) {
  const buf = Buffer.alloc(156);
  buf.write("VPIN", 0, "ascii");
  buf.writeUInt16LE(1, 4);
  buf.writeUInt16LE(0, 6);
  buf.writeUInt32LE(sequence >>> 0, 8);
  buf.writeBigUInt64LE(BigInt(senderTimeNs), 12);
  buf.writeUInt8(2, 20);
  controllers.forEach((c, i) => {
    const o = 24 + 64 * i;
    buf.writeUInt8(c.valid ? 1 : 0, o);
    buf.writeUInt32LE(c.buttons >>> 0, o + 4);
    c.position.forEach((v, k) => buf.writeDoubleLE(v, o + 8 + 8 * k));
    c.orientation.forEach((v, k) => buf.writeDoubleLE(v, o + 32 + 8 * k));
  });
  buf.writeUInt32LE(crc32(buf.subarray(0, 152)), 152);
  return buf;
}
