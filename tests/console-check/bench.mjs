// The console's figures (a benchmark, not a test: it prints, it never fails on a figure), run by
// launch-scripts/bench-console.sh against a live graph with the rendered camera:
//   bench.mjs --url https://127.0.0.1:PORT --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR
//             [--duration S] [--label TEXT]
// One page in Debian's Chromium (headless) holds control and drives the arm with the keyboard (Space held,
// D and A in turn: the page sends its 60 Hz packets) for --duration seconds while vpsc/operator_input and
// vpsc/safe_joint_commands are recorded. Figures:
//  - browser input -> joint command: each packet's sender time (the page's clock, read from the frames the page
//    sent, through playwright's WebSocket events) to the first vpsc/safe_joint_commands sample of the
//    manipulator whose source_stamp is that packet's console receive stamp (the vpsc/operator_input sample
//    with its sequence number), as the recorder saw it; median / p99 (the packets the solver used: it runs at
//    its own rate and takes the newest goal). Beside it the console's own status `latency` (its receipt of a
//    packet -> the safe command carrying that stamp, seen by the console);
//  - camera capture -> frame displayed: window.vpscConsole.frameAgesMs (the page's estimate of console time
//    at display - capture stamp); median / p99;
//  - bandwidth: bytes per second the page received on its socket (camera frames and status), and frames/s shown.
import { mkdirSync } from "node:fs";
import path from "node:path";
import { setPrefix, runMain, parseArgs, say, fail, sleep, waitFor, launchChromium, openConsole, takeControl, focusPage, Recorder } from "./lib.mjs";

setPrefix("bench");
const usage = "usage: bench.mjs --url URL --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR [--duration S] [--label TEXT]";
const spec = {
  url: { required: true }, token: { required: true }, cert: { required: true }, ca: { required: true },
  bag: { required: true }, out: { required: true }, duration: { number: true, default: 20 }, label: { default: "" },
  "run-dir": {}, "console-pid": {},
};

const quantile = (sorted, q) => sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] : NaN;
const figures = (values) => {
  const s = [...values].sort((a, b) => a - b);
  return { median: quantile(s, 0.5), p99: quantile(s, 0.99), n: s.length };
};
const fmt = (f) => `median ${f.median.toFixed(1)} ms, p99 ${f.p99.toFixed(1)} ms (${f.n} samples)`;

async function main() {
  const args = parseArgs(process.argv.slice(2), spec, usage);
  if (!(args.duration >= 5 && args.duration <= 600)) throw new Error(`--duration: ${args.duration} s, expected 5-600`);
  mkdirSync(args.out, { recursive: true });
  const recorder = new Recorder(args.bag, path.join(args.out, "bench.mcap"), ["vpsc/operator_input", "vpsc/safe_joint_commands"]);
  await recorder.start();
  const browser = await launchChromium(args.cert);
  const { page } = await openConsole(browser, { url: args.url, token: args.token, name: "bench" });

  // What the page's socket carries, both ways.
  const sent = new Map();  // packet sequence -> sender time, ns since the epoch (BigInt)
  let received = 0, frameBytes = 0, frames = 0, counting = false;
  page.on("websocket", (ws) => {
    ws.on("framesent", ({ payload }) => {
      if (typeof payload === "string") return;
      const b = Buffer.from(payload);
      if (b.length === 156 && b.toString("ascii", 0, 4) === "VPIN") sent.set(b.readUInt32LE(8), b.readBigUInt64LE(12));
    });
    ws.on("framereceived", ({ payload }) => {
      if (!counting) return;
      if (typeof payload === "string") { received += Buffer.byteLength(payload); return; }
      received += payload.length;
      frameBytes += payload.length;
      frames += 1;
    });
  });
  // The page opened its socket before the listener: reload so that playwright sees the socket from its start.
  await page.reload({ waitUntil: "load" });
  await waitFor(() => page.evaluate(() => !!(window.vpscConsole && window.vpscConsole.socketState === "open" &&
    window.vpscConsole.status)), 30000, "the reloaded page's socket open and a status received");
  await takeControl(page, "bench");
  await focusPage(page);

  const framesBefore = await page.evaluate(() => window.vpscConsole.framesShown);
  const t0 = Date.now();
  counting = true;
  await page.keyboard.down("Space");
  const latencies = [];
  for (let i = 0; Date.now() - t0 < args.duration * 1000; i++) {
    const key = i % 2 ? "KeyA" : "KeyD";
    await page.keyboard.down(key);
    await sleep(1000);
    await page.keyboard.up(key);
    const s = await page.evaluate(() => window.vpscConsole.status && window.vpscConsole.status.latency);
    if (s) latencies.push(s);
  }
  await page.keyboard.up("Space");
  counting = false;
  const seconds = (Date.now() - t0) / 1000;
  const framesShown = (await page.evaluate(() => window.vpscConsole.framesShown)) - framesBefore;
  const frameAges = await page.evaluate(() => window.vpscConsole.frameAgesMs.slice());
  const status = await page.evaluate(() => window.vpscConsole.status);
  await sleep(500);
  await recorder.stop();

  // Browser input -> joint command, from the recording.
  const inputs = recorder.rows("vpsc/operator_input");
  const commands = recorder.rows("vpsc/safe_joint_commands").filter((r) => r.arm === "manipulator");
  const firstCommandBySource = new Map();
  for (const c of commands) {
    const key = `${c["source_stamp.sec"]}.${c["source_stamp.nanosec"]}`;
    if (!firstCommandBySource.has(key)) firstCommandBySource.set(key, c.log_time_ns);
  }
  const endToEnd = [], browserToConsole = [];
  for (const r of inputs) {
    const senderNs = sent.get(r.sample_number);
    if (senderNs === undefined) continue;
    const receiveNs = BigInt(r["header.stamp.sec"]) * 1000000000n + BigInt(r["header.stamp.nanosec"]);
    browserToConsole.push(Number(receiveNs - senderNs) / 1e6);
    const at = firstCommandBySource.get(`${r["header.stamp.sec"]}.${r["header.stamp.nanosec"]}`);
    if (at !== undefined) endToEnd.push(Number(at - senderNs) / 1e6);
  }
  if (!endToEnd.length) fail(`no safe joint command carried the stamp of a packet the page sent (${sent.size} packets sent, ${inputs.length} inputs, ${commands.length} commands recorded)`);
  const label = args.label ? `${args.label}: ` : "";
  const cam = status && status.camera;
  say(`${label}camera ${cam ? `${cam.width}x${cam.height} at ${cam.rateHz.toFixed(1)} Hz` : "(none in the status)"}; ${seconds.toFixed(1)} s of keyboard input, ${sent.size} packets sent`);
  say(`${label}browser input -> safe joint command (recorded): ${fmt(figures(endToEnd))}`);
  say(`${label}browser -> console receipt: ${fmt(figures(browserToConsole))}`);
  const last = latencies[latencies.length - 1];
  if (last) say(`${label}console status latency (console receipt -> safe joint command, last 5 s): median ${last.medianMs.toFixed(1)} ms, p99 ${last.p99Ms.toFixed(1)} ms (${last.samples} samples)`);
  say(`${label}camera capture -> frame displayed (frameAgesMs): ${fmt(figures(frameAges))}`);
  say(`${label}bandwidth: ${(received / seconds / 1e6).toFixed(3)} MB/s received by the page (${(received / seconds * 8 / 1e6).toFixed(2)} Mbit/s; ` +
    `status ${((received - frameBytes) / seconds / 1e3).toFixed(1)} kB/s), ${(frames / seconds).toFixed(1)} camera frames/s received, ${(framesShown / seconds).toFixed(1)} shown`);
  if (frames) {
    const perFrame = frameBytes / frames;
    say(`${label}camera frames: ${frames}, ${(perFrame / 1e3).toFixed(1)} kB each on average (JPEG + 44-byte header); at 30 frames/s that is ${(perFrame * 30 * 8 / 1e6).toFixed(1)} Mbit/s per client`);
  }
}

runMain(main);
