// Bad input over the console's WebSocket, from Node (ws), against a live graph
// (tests/integration/console_check.sh):
//   hostile_check.mjs --url https://127.0.0.1:PORT --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR
// Checks: the upgrade is refused without the token or with a wrong one (401), with another subprotocol
// (400) and from another site's Origin (403); then, with vpsc/operator_input recorded, a controlling client
// sends five good packets (accepted: exactly those five samples on vpsc/operator_input) followed by garbage
// binary (truncated, oversized, bad magic, version, CRC, reserved field), an old packet replayed (late), a
// repeated and an out-of-order number,
// an oversized text frame, broken JSON, an unknown op, a mistyped member, an unconfirmed reset; a viewer
// sends good packets and asks for a reset. Each is answered `refused` with its kind, counted in the status's
// console.refused, and nothing of it reaches vpsc/operator_input; a viewer sending 20 refused frames in a
// row is closed (1008); afterwards the console still serves the page and new sockets.
import { readFileSync, mkdirSync } from "node:fs";
import path from "node:path";
import WebSocket from "ws";
import {
  setPrefix, runMain, parseArgs, say, fail, sleep, waitFor, nowNs, httpsGet, Recorder, encodePacket, crc32, atCleanup,
} from "./lib.mjs";

setPrefix("hostile_check");
const usage = "usage: hostile_check.mjs --url URL --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR";
const spec = {
  url: { required: true }, token: { required: true }, cert: { required: true }, ca: { required: true },
  bag: { required: true }, out: { required: true }, "run-dir": {}, "console-pid": {},
};
const protocol = "vpsc.console.v1";

/// A client of the console's socket keeping every JSON message it was sent.
class Client {
  constructor(name) { this.name = name; this.messages = []; this.closed = null; this.refusedUpgrade = null; }
  async connect(wsUrl, { ca, protocols = protocol, headers = {}, origin } = {}) {
    this.ws = new WebSocket(wsUrl, protocols, { ca, headers, origin, handshakeTimeout: 10000 });
    atCleanup(() => this.ws.terminate());
    this.ws.on("message", (data, isBinary) => { if (!isBinary) this.messages.push(JSON.parse(data.toString())); });
    this.ws.on("close", (code, reason) => { this.closed = { code, reason: reason.toString() }; });
    this.ws.on("unexpected-response", (req, res) => { this.refusedUpgrade = res.statusCode; res.resume(); });
    this.ws.on("error", (e) => { this.error = e.message; });
    await waitFor(() => this.ws.readyState === WebSocket.OPEN || this.refusedUpgrade || this.closed || this.error, 15000, `${this.name}: connected or refused`);
    return this;
  }
  last(op) { return [...this.messages].reverse().find((m) => m.op === op) || null; }
  count(op) { return this.messages.filter((m) => m.op === op).length; }
  send(obj) { this.ws.send(typeof obj === "string" || Buffer.isBuffer(obj) ? obj : JSON.stringify(obj)); }
  /// Sends `frame` and waits for a `refused` answer of `kind` (what the console counted it as).
  async refused(frame, kind, what) {
    const before = this.messages.length;
    this.send(frame);
    const m = await waitFor(() => this.messages.slice(before).find((x) => x.op === "refused"), 5000,
      `${this.name}: a 'refused' answer to ${what}`);
    if (m.kind !== kind) fail(`${this.name}: ${what} refused as '${m.kind}' (${m.why}), expected '${kind}'`);
    await sleep(350);  // refusals are answered at most a few a second
    return m;
  }
}

const pose = (x) => ({ valid: true, buttons: 0, position: [x, 1.0, -0.3], orientation: [0, 0, 0, 1] });
const packet = (sequence) => encodePacket({ sequence, controllers: [pose(0.2), pose(-0.2)] });

async function main() {
  const args = parseArgs(process.argv.slice(2), spec, usage);
  mkdirSync(args.out, { recursive: true });
  const ca = readFileSync(args.ca);
  const wsBase = args.url.replace(/^https:/, "wss:");
  const good = `${wsBase}/ws?token=${args.token}`;

  // The upgrade's own checks.
  const host = new URL(args.url).host;
  for (const [what, url, opts, status] of [
    ["no token", `${wsBase}/ws`, {}, 401],
    ["a wrong token", `${wsBase}/ws?token=${"f".repeat(32)}`, {}, 401],
    ["another subprotocol", good, { protocols: "vpsc.console.v0" }, 400],
    ["another site's Origin", good, { origin: "https://evil.example" }, 403]]) {
    const c = await new Client(what).connect(url, { ca, ...opts });
    if (c.refusedUpgrade !== status) fail(`the upgrade with ${what} got ${c.refusedUpgrade ?? "connected"}, expected HTTP ${status}`);
  }
  const sameOrigin = await new Client("same origin").connect(good, { ca, origin: `https://${host}` });
  if (sameOrigin.ws.readyState !== WebSocket.OPEN) fail(`the upgrade with Origin https://${host} was refused (${sameOrigin.refusedUpgrade})`);
  sameOrigin.ws.close();
  say("upgrade refused without the token (401), with a wrong one (401), another subprotocol (400), another site's Origin (403)");

  const recorder = new Recorder(args.bag, path.join(args.out, "hostile.mcap"), ["vpsc/operator_input", "vpsc/ee_goal"]);
  await recorder.start();
  const a = await new Client("controller").connect(good, { ca });
  const v = await new Client("viewer").connect(good, { ca });
  for (const c of [a, v]) {
    await waitFor(() => c.last("hello") && c.last("status"), 10000, `${c.name}: hello and a status`);
    if (c.last("hello").protocol !== protocol) fail(`${c.name}: hello says protocol '${c.last("hello").protocol}'`);
  }
  a.send({ op: "hello", name: "hostile controller" });
  a.send({ op: "takeControl" });
  await waitFor(() => { const m = a.last("control"); return m && m.you; }, 10000, "control granted to the first client");
  const refusedBefore = { ...(a.last("status").console.refused || {}) };

  // Five good packets: exactly these reach DDS.
  const goodFrom = nowNs();
  const sentGood = [];
  for (let s = 1; s <= 5; s++) { sentGood.push(packet(s)); a.send(sentGood.at(-1)); await sleep(20); }
  const base = packet(6);
  const corrupt = (fn) => { const b = Buffer.from(base); fn(b); return b; };
  const withCrc = (b) => { b.writeUInt32LE(crc32(b.subarray(0, 152)), 152); return b; };
  // Replays first, within restart_after_s (1 s) of the last good packet: after that long a silent stream may
  // restart at any number (a restarted sender), as at vpsc-input-bridge. A frame given as a function is made
  // when it is sent: a packet sent now with an old number is judged by the sequence rules (duplicate, order),
  // while the exact bytes of an earlier packet carry its old send time and are refused as late first.
  const cases = [
    [() => packet(5), "duplicate", "packet 5 again, sent now"],
    [() => packet(2), "order", "packet 2 after 5, sent now"],
    // 0.7 s after it was first sent (the two answers above are paced): late whatever its number.
    [sentGood[2], "late", "the exact bytes of packet 3 again, sent well over max_packet_delay_ms later"],
    [Buffer.from("garbage!"), "magic", "8 bytes of garbage"],
    [Buffer.from(base.subarray(0, 100)), "truncated", "the first 100 bytes of a packet"],
    [Buffer.concat([base, Buffer.alloc(44)]), "oversized", "200 bytes"],
    [withCrc(corrupt((b) => b.write("XXXX", 0, "ascii"))), "magic", "a packet with magic XXXX"],
    [withCrc(corrupt((b) => b.writeUInt16LE(2, 4))), "version", "a version-2 packet"],
    [corrupt((b) => { b[60] ^= 0xff; }), "crc", "a packet with a flipped byte"],
    [withCrc(corrupt((b) => b.writeUInt32LE(0x80, 28))), "field", "a packet with a reserved button bit"],
    ["x".repeat(5000), "oversized_text", "a 5000-byte text frame"],
    ["{not json", "json", "broken JSON"],
    [{ op: "selfDestruct" }, "unknown_op", "an unknown op"],
    [{ op: "hello", name: 42 }, "bad_member", "hello with a number for a name"],
    [{ op: "resetSafetyGate", confirm: false }, "reset_unconfirmed", "an unconfirmed reset"],
    [{ op: "resetSafetyGate" }, "bad_member", "a reset without its confirm member"],
  ];
  for (const [frame, kind, what] of cases) await a.refused(typeof frame === "function" ? frame() : frame, kind, what);
  await v.refused(packet(7), "not_controller", "a viewer's good packet");
  await v.refused({ op: "resetSafetyGate", confirm: true }, "reset_not_controller", "a viewer's confirmed reset");
  say(`every bad frame refused with its kind: ${cases.map((c) => c[1]).join(", ")}, not_controller, reset_not_controller`);

  // The counts in the status.
  await sleep(500);
  const refused = a.last("status").console.refused || {};
  for (const kind of [...cases.map((c) => c[1]), "not_controller", "reset_not_controller"]) {
    if (!((refused[kind] || 0) > (refusedBefore[kind] || 0))) fail(`status console.refused.${kind} = ${refused[kind]} (was ${refusedBefore[kind]}): not counted`);
  }
  for (const [kind, n] of [["token", 2], ["origin", 1], ["subprotocol", 1]]) {
    if (!((refused[kind] || 0) >= n)) fail(`status console.refused.${kind} = ${refused[kind]}: the ${n} refused upgrades not counted`);
  }
  say(`status console.refused: ${JSON.stringify(refused)}`);

  // 20 refused frames in a row close the socket.
  const w = await new Client("flooding viewer").connect(good, { ca });
  for (let i = 0; i < 25 && !w.closed; i++) { w.send(packet(100 + i)); await sleep(20); }
  await waitFor(() => w.closed, 10000, "the flooding viewer closed after 20 refused frames");
  if (w.closed.code !== 1008) fail(`the flooding viewer was closed with ${w.closed.code}, expected 1008`);
  say(`a viewer sending 25 packets was closed with 1008 ('${w.closed.reason}')`);
  await sleep(500);
  await recorder.stop();

  const inputs = recorder.rows("vpsc/operator_input").filter((r) => r.log_time_ns >= goodFrom);
  const numbers = inputs.map((r) => r.sample_number);
  say(`vpsc/operator_input after the good packets: ${inputs.length} samples, numbers ${numbers.join(",")}`);
  if (inputs.length !== 5 || numbers.some((n, i) => n !== i + 1)) fail(`expected exactly the five good packets (1..5) on vpsc/operator_input, got ${numbers.join(",") || "none"}`);

  // Still serving.
  if (a.closed) fail(`the controller's socket closed (${JSON.stringify(a.closed)}): refusals answered, never a close below 20 in a row`);
  const page = await httpsGet(`${args.url}/?token=${args.token}`, { ca: args.ca });
  if (page.status !== 200) fail(`after the bad input GET / answered ${page.status}`);
  const late = await new Client("late client").connect(good, { ca });
  await waitFor(() => late.last("status"), 10000, "a status to a client connecting after the bad input");
  say("every check passed");
}

runMain(main);
