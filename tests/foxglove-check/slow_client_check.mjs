// A client that stops reading cannot hurt the graph or the other clients (tests/integration/
// foxglove_slow_client.sh starts the graph and the bridge, then this):
//   node slow_client_check.mjs --url ws://127.0.0.1:PORT --bridge-pid PID --queue-mib N [--pause-s 10]
//                              [--timeout-s 90]
// A "reader" client subscribes to the joint states, the solver's status and the components' status; then a
// "stalled" client to every channel (the raw camera image too: 2.8 MB a frame at 1280x720). Once it has read
// 3 raw images it stops reading its socket (ws pause(): the bridge's writes to it back up) for --pause-s
// seconds, while the reader reads normally. Checked:
// - the reader keeps receiving: every whole second of the pause brings it joint states (never a second
//   with none), and vpsc/solver_status keeps coming with its cycle counter going up (the solver runs on);
//   the reader's joint-state rate and the solver's cycle rate during the pause are at least half what they
//   were in the seconds before it (a factor a busy machine does not reach; a back-pressured graph would);
// - the bridge's resident memory (/proc/PID/status VmRSS) stays below the baseline before the pause plus
//   2 x the client queue cap (--queue-mib: the stalled client's queue holds at most the cap; the second cap
//   is for the allocator's slack and the frame in the socket library's buffer) plus 32 MiB (Cyclone's receive
//   buffers grow by ~1 kB/s, the reader's traffic), the baseline measured over the second before the stall,
//   the bridge serving both clients. Without the cap the stalled client's share would grow by 2.8 MB a frame;
// - the bridge lost frames for the stalled client (its status, "D frames dropped, E expired (older than
//   T ms)": D + E goes up): dropped when its queue was full, expired when they waited longer than
//   client_max_delay_ms -- either way it was bounded;
// - afterwards the stalled client is still connected and receives new joint states again (newest kept).
// These are correctness checks with generous bounds; no timing is measured. Exit 0 with a last line
// "foxglove-slow-client: OK ..." when every check passed.
import * as L from "./lib.mjs";

L.setPrefix("foxglove-slow-client");
const usage = "usage: node slow_client_check.mjs --url ws://HOST:PORT --bridge-pid PID --queue-mib N [--pause-s S] [--timeout-s S]";
const args = L.parseArgs(process.argv.slice(2), {
  url: { required: true }, "bridge-pid": { required: true, number: true }, "queue-mib": { required: true, number: true },
  "pause-s": { number: true, default: 10 }, "timeout-s": { number: true, default: 90 },
}, usage);
const timeoutMs = args["timeout-s"] * 1000;
const pid = args["bridge-pid"];
const clients = [];

async function main() {
  await L.waitForServer(args.url, timeoutMs);
  const needed = ["vpsc/joint_states", "vpsc/solver_status", "vpsc/component_status", "vpsc/camera/image"];
  const reader = new L.TestClient(args.url, ["foxglove.websocket.v1"], "reader");
  clients.push(reader);
  await reader.waitOpen(timeoutMs);
  await reader.waitChannels(needed, timeoutMs);
  const jointArrivals = [], solverArrivals = [];
  let lastJointStamp = 0n;
  reader.subscribeTopic("vpsc/joint_states", { onMessage: (m) => { jointArrivals.push(Date.now()); lastJointStamp = L.stampNs(m.header.stamp); } });
  reader.subscribeTopic("vpsc/solver_status", { onMessage: (m) => solverArrivals.push({ t: Date.now(), cycle: m.cycle, solveMs: m.solve_time_ms }) });
  // The bridge's own status: "... N bytes queued (M in sockets), D frames dropped, E expired (older than T ms)"
  // (and WARN when D + E grew).
  const bridgeStatus = [];
  reader.subscribeTopic("vpsc/component_status", { onMessage: (m) => { if (m.component_name === "vpsc-foxglove-bridge") bridgeStatus.push(m.message); } });
  // Frames lost for room (dropped) or age (expired): which of the two depends on how fast the camera runs.
  const droppedOf = (text) => {
    const d = /(\d+) frames dropped, (\d+) expired/.exec(text);
    return d ? Number(d[1]) + Number(d[2]) : null;
  };
  // (Its first status may be from before it served anyone: "serving on ws://...".)
  const lastDropped = () => (bridgeStatus.length ? droppedOf(bridgeStatus[bridgeStatus.length - 1]) : null);
  await L.waitFor(() => jointArrivals.length >= 50 && solverArrivals.length >= 5 && lastDropped() !== null, timeoutMs,
    "the reader receiving joint states, solver status and the bridge's status with its dropped-frame count",
    () => `joint states ${jointArrivals.length}, solver status ${solverArrivals.length}, the bridge's last status "${bridgeStatus[bridgeStatus.length - 1] ?? ""}" (expected "... D frames dropped, E expired")`);

  // The client to be stalled subscribes to everything and reads normally for 3 raw images.
  const stalled = new L.TestClient(args.url, ["foxglove.sdk.v1"], "stalled client");
  clients.push(stalled);
  await stalled.waitOpen(timeoutMs);
  await stalled.waitChannels(needed, timeoutMs);
  for (const ch of stalled.channels.values()) stalled.subscribe(ch.id, { decode: false });
  await L.waitFor(() => stalled.statsOfTopic("vpsc/camera/image").count >= 3 && stalled.statsOfTopic("vpsc/foxglove/camera/image").count >= 1,
    timeoutMs, "the stalled client's first raw images and JPEG");
  // Baseline: the bridge serving both clients everything they subscribed (the JPEG made, the images sent),
  // over a second.
  let baseline = 0;
  for (let i = 0; i < 10; i++) { baseline = Math.max(baseline, L.vmRssKb(pid)); await L.sleep(100); }
  const capKb = args["queue-mib"] * 1024;
  const boundKb = baseline + 2 * capKb + 32 * 1024;
  // The stall: the pause itself is the test's subject (10 s as the issue says), not a synchronisation.
  stalled.ws.pause();
  const pauseStart = Date.now();
  const pauseEnd = pauseStart + args["pause-s"] * 1000;
  const cycleAtPause = solverArrivals[solverArrivals.length - 1].cycle;
  const droppedAtPause = lastDropped();
  const statusesAtPause = bridgeStatus.length;
  const imagesAtPause = stalled.statsOfTopic("vpsc/camera/image").count;
  let peak = 0;
  while (Date.now() < pauseEnd) {
    peak = Math.max(peak, L.vmRssKb(pid));
    await L.sleep(100);
  }
  const stampAtResume = lastJointStamp;

  const seconds = Math.floor(args["pause-s"]);
  const perSecond = (arrivals) => {
    const bins = new Array(seconds).fill(0);
    for (const t of arrivals) { const b = Math.floor((t - pauseStart) / 1000); if (b >= 0 && b < seconds) bins[b]++; }
    return bins;
  };
  const joints = perSecond(jointArrivals);
  if (joints.some((n) => n === 0)) L.fail(`the reader got no joint states in second ${joints.indexOf(0) + 1} of the stall (per second: ${joints.join(", ")})`);
  const solverDuring = solverArrivals.filter((x) => x.t >= pauseStart && x.t < pauseEnd);
  if (!solverDuring.length) L.fail("no vpsc/solver_status reached the reader during the stall");
  const cycleAtEnd = solverDuring[solverDuring.length - 1].cycle;
  if (!(cycleAtEnd > cycleAtPause)) L.fail(`the solver's cycle did not go up during the stall (${cycleAtPause} -> ${cycleAtEnd})`);
  L.say(`reader during the ${args["pause-s"]} s stall: joint states every second (per second: ${joints.join(", ")}); ${solverDuring.length} solver status messages, cycle ${cycleAtPause} -> ${cycleAtEnd}`);
  // Rates during the stall against the same reader's over the seconds before it (up to 5 s): the joint
  // states it receives and the solver's cycles (its cycle counter per second). Half the rate before is the
  // bound: a stall that held the bridge's other clients or the graph back would take them towards zero,
  // while two neighbouring windows on a busy machine differ by far less than a factor of two.
  const beforeFrom = Math.max(jointArrivals[0], pauseStart - 5000);
  const rate = (arrivals, from, to) => arrivals.filter((t) => t >= from && t < to).length / ((to - from) / 1000);
  const jointRateBefore = rate(jointArrivals, beforeFrom, pauseStart), jointRateDuring = rate(jointArrivals, pauseStart, pauseEnd);
  if (pauseStart - beforeFrom < 1000) L.fail(`less than 1 s of joint states before the stall to compare with (${pauseStart - beforeFrom} ms)`);
  if (jointRateDuring < 0.5 * jointRateBefore) {
    L.fail(`the reader's joint states fell from ${jointRateBefore.toFixed(1)}/s before the stall to ${jointRateDuring.toFixed(1)}/s during it (bound: half)`);
  }
  const cycleRate = (from, to) => {
    const inside = solverArrivals.filter((x) => x.t >= from && x.t < to);
    if (inside.length < 2) return null;
    const a = inside[0], b = inside[inside.length - 1];
    return (Number(b.cycle) - Number(a.cycle)) / ((b.t - a.t) / 1000);
  };
  const cyclesBefore = cycleRate(beforeFrom, pauseStart), cyclesDuring = cycleRate(pauseStart, pauseEnd);
  if (cyclesBefore === null || cyclesDuring === null) L.fail("too few solver status messages around the stall to compare the solver's cycle rate");
  if (cyclesDuring < 0.5 * cyclesBefore) {
    L.fail(`the solver's cycle rate fell from ${cyclesBefore.toFixed(1)} Hz before the stall to ${cyclesDuring.toFixed(1)} Hz during it (bound: half)`);
  }
  // The solve time is printed, not checked: a timing (the benchmark's job, docs/results/foxglove-bridge.md).
  const median = (xs) => { const v = [...xs].sort((p, q) => p - q); return v.length ? v[Math.floor(v.length / 2)] : NaN; };
  const solveBefore = median(solverArrivals.filter((x) => x.t >= beforeFrom && x.t < pauseStart).map((x) => x.solveMs));
  const solveDuring = median(solverDuring.map((x) => x.solveMs));
  L.say(`rates before -> during the stall: reader's joint states ${jointRateBefore.toFixed(1)} -> ${jointRateDuring.toFixed(1)}/s, solver cycles ${cyclesBefore.toFixed(1)} -> ${cyclesDuring.toFixed(1)} Hz (each at least half; solve time median ${solveBefore.toFixed(3)} -> ${solveDuring.toFixed(3)} ms, not checked)`);
  if (peak > boundKb) L.fail(`the bridge's VmRSS reached ${(peak / 1024).toFixed(1)} MiB during the stall, above the bound ${(boundKb / 1024).toFixed(1)} MiB (baseline ${(baseline / 1024).toFixed(1)} MiB + 2 x ${args["queue-mib"]} MiB queue cap + 32 MiB)`);
  L.say(`bridge memory: VmRSS ${(baseline / 1024).toFixed(1)} MiB before, at most ${(peak / 1024).toFixed(1)} MiB during the stall (bound ${(boundKb / 1024).toFixed(1)} MiB = baseline + 2 x ${args["queue-mib"]} MiB queue cap + 32 MiB)`);

  // The bridge lost frames for the stalled client (dropped for room or expired: bounded, not growing), as its
  // status says (it is sent on every change of the count and at 1 Hz).
  await L.waitFor(() => bridgeStatus.slice(statusesAtPause).some((t) => droppedOf(t) > droppedAtPause), timeoutMs,
    "the bridge's status reporting frames dropped or expired for the stalled client",
    () => `its last status: "${bridgeStatus[bridgeStatus.length - 1]}"`);
  const droppedNow = Math.max(...bridgeStatus.slice(statusesAtPause).map(droppedOf));
  L.say(`the bridge dropped or expired ${droppedNow - droppedAtPause} frames for the stalled client (its status: "${bridgeStatus[bridgeStatus.length - 1]}")`);

  // After the stall: still connected, and fresh data again (the newest kept).
  stalled.ws.resume();
  const stalledJoints = stalled.statsOfTopic("vpsc/joint_states");
  const sub = stalled.received.get(stalledJoints.id);
  let newest = 0n;
  sub.decode = true;  // from now on: to see the stamps it gets
  sub.onMessage = (m) => { const t = L.stampNs(m.header.stamp); if (t > newest) newest = t; };
  await L.waitFor(() => newest > stampAtResume || stalled.closed, timeoutMs, "the stalled client receiving joint states newer than the stall's end");
  if (stalled.closed) L.fail(`the stalled client was disconnected: ${JSON.stringify(stalled.closed)}`);
  L.say(`stalled client after the stall: still connected, receiving new joint states again (${stalled.statsOfTopic("vpsc/camera/image").count - imagesAtPause} raw images reached it since the stall began)`);
  L.say("OK (a stalled client loses frames; the other client, the solver and the bridge's memory are unaffected)");
}

L.runMain(main, async () => { for (const c of clients) c.close(); });
