// A client that stops reading cannot hurt the graph or the other clients (tests/integration/
// foxglove_slow_client.sh starts the graph and the bridge, then this):
//   node slow_client_check.mjs --url ws://127.0.0.1:PORT --bridge-pid PID --queue-mib N [--pause-s 10]
//                              [--timeout-s 90]
// A "stalled" client subscribes to every channel (the raw camera image too: 0.7 MB a frame), a "reader"
// client to the joint states, the solver's status, the components' status and the JPEG channel. Once both
// receive, the stalled client stops reading its socket (ws pause(): the bridge's writes to it back up) for
// --pause-s seconds, while the reader reads normally. Checked:
// - the reader keeps receiving: every whole second of the pause brings it joint states (never a second
//   with none), and vpsc/solver_status keeps coming with its cycle counter going up (the solver runs on);
// - the bridge's resident memory (/proc/PID/status VmRSS) stays below the baseline before the pause plus
//   2 x the client queue cap (--queue-mib: the stalled client's queue holds at most the cap; the second cap
//   is for the allocator's slack and the frame in the socket library's buffer) plus 32 MiB (Cyclone's receive
//   buffers grow by ~1 kB/s, the reader's traffic). Without the cap the stalled client's share alone would grow
//   by the raw image rate (~20 MB/s at 30 Hz) -- far beyond the bound within the pause;
// - afterwards the stalled client is still connected, has lost frames of the bulky JPEG channel (fewer than
//   the reader got) and receives new ones again (newest kept).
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
  const stalled = new L.TestClient(args.url, ["foxglove.sdk.v1"], "stalled client");
  const reader = new L.TestClient(args.url, ["foxglove.websocket.v1"], "reader");
  clients.push(stalled, reader);
  const needed = ["vpsc/joint_states", "vpsc/solver_status", "vpsc/component_status", "vpsc/camera/image", "vpsc/foxglove/camera/image"];
  for (const c of clients) { await c.waitOpen(timeoutMs); await c.waitChannels(needed, timeoutMs); }
  for (const ch of stalled.channels.values()) stalled.subscribe(ch.id, { decode: false });
  const jointArrivals = [], solverArrivals = [];
  let lastJointStamp = 0n;
  reader.subscribeTopic("vpsc/joint_states", { onMessage: (m) => { jointArrivals.push(Date.now()); lastJointStamp = L.stampNs(m.header.stamp); } });
  reader.subscribeTopic("vpsc/solver_status", { onMessage: (m) => solverArrivals.push({ t: Date.now(), cycle: m.cycle }) });
  let bridgeStatus = "";
  reader.subscribeTopic("vpsc/component_status", { onMessage: (m) => { if (m.component_name === "vpsc-foxglove-bridge") bridgeStatus = m.message; } });
  reader.subscribeTopic("vpsc/foxglove/camera/image", { decode: false });
  const count = (c, t) => c.statsOfTopic(t).count;
  await L.waitFor(() => count(stalled, "vpsc/camera/image") >= 3 && count(stalled, "vpsc/foxglove/camera/image") >= 3 &&
      jointArrivals.length >= 50 && solverArrivals.length >= 5, timeoutMs, "both clients receiving (raw and JPEG images, joint states, solver status)");

  // Baseline: the bridge serving both clients normally.
  let baseline = 0;
  for (let i = 0; i < 10; i++) { baseline = Math.max(baseline, L.vmRssKb(pid)); await L.sleep(100); }
  const capKb = args["queue-mib"] * 1024;
  const boundKb = baseline + 2 * capKb + 32 * 1024;

  // The stall: the pause itself is the test's subject (10 s as the issue says), not a synchronisation.
  stalled.ws.pause();
  const pauseStart = Date.now();
  const pauseEnd = pauseStart + args["pause-s"] * 1000;
  const cycleAtPause = solverArrivals[solverArrivals.length - 1].cycle;
  const jpegBefore = { stalled: count(stalled, "vpsc/foxglove/camera/image"), reader: count(reader, "vpsc/foxglove/camera/image") };
  let peak = 0;
  while (Date.now() < pauseEnd) {
    peak = Math.max(peak, L.vmRssKb(pid));
    await L.sleep(100);
  }
  const stampAtResume = lastJointStamp;
  stalled.ws.resume();

  const seconds = Math.floor(args["pause-s"]);
  const perSecond = (arrivals) => {
    const bins = new Array(seconds).fill(0);
    for (const t of arrivals) { const b = Math.floor((t - pauseStart) / 1000); if (b >= 0 && b < seconds) bins[b]++; }
    return bins;
  };
  const joints = perSecond(jointArrivals);
  if (joints.some((n) => n === 0)) L.fail(`the reader got no joint states in second ${joints.indexOf(0) + 1} of the stall (per second: ${joints.join(", ")})`);
  const solverDuring = solverArrivals.filter((s) => s.t >= pauseStart && s.t < pauseEnd);
  if (!solverDuring.length) L.fail("no vpsc/solver_status reached the reader during the stall");
  const cycleAtEnd = solverDuring[solverDuring.length - 1].cycle;
  if (!(cycleAtEnd > cycleAtPause)) L.fail(`the solver's cycle did not go up during the stall (${cycleAtPause} -> ${cycleAtEnd})`);
  L.say(`reader during the ${args["pause-s"]} s stall: joint states every second (per second: ${joints.join(", ")}); ${solverDuring.length} solver status messages, cycle ${cycleAtPause} -> ${cycleAtEnd}`);
  if (peak > boundKb) L.fail(`the bridge's VmRSS reached ${(peak / 1024).toFixed(1)} MiB during the stall, above the bound ${(boundKb / 1024).toFixed(1)} MiB (baseline ${(baseline / 1024).toFixed(1)} MiB + 2 x ${args["queue-mib"]} MiB queue cap + 32 MiB)`);
  L.say(`bridge memory: VmRSS ${(baseline / 1024).toFixed(1)} MiB before, at most ${(peak / 1024).toFixed(1)} MiB during the stall (bound ${(boundKb / 1024).toFixed(1)} MiB = baseline + 2 x ${args["queue-mib"]} MiB queue cap + 32 MiB)`);

  // After the stall: still connected, fresh data again, and it lost JPEG frames the reader got.
  const stalledJoints = stalled.statsOfTopic("vpsc/joint_states");
  stalled.received.get(stalledJoints.id).decode = true;  // from now on: to see the stamps it gets
  let newest = 0n;
  stalled.received.get(stalledJoints.id).onMessage = (m) => { const s = L.stampNs(m.header.stamp); if (s > newest) newest = s; };
  await L.waitFor(() => newest > stampAtResume || stalled.closed, timeoutMs, "the stalled client receiving joint states newer than the stall's end");
  if (stalled.closed) L.fail(`the stalled client was disconnected: ${JSON.stringify(stalled.closed)}`);
  const jpegAfter = { stalled: count(stalled, "vpsc/foxglove/camera/image"), reader: count(reader, "vpsc/foxglove/camera/image") };
  const lostBy = (jpegAfter.reader - jpegBefore.reader) - (jpegAfter.stalled - jpegBefore.stalled);
  if (lostBy <= 0) L.fail(`the stalled client lost no JPEG frames (it got ${jpegAfter.stalled - jpegBefore.stalled} since the stall began, the reader ${jpegAfter.reader - jpegBefore.reader}): its queue did not drop`);
  L.say(`stalled client after the stall: still connected, receiving new joint states again; since the stall began it got ${jpegAfter.stalled - jpegBefore.stalled} JPEG frames, the reader ${jpegAfter.reader - jpegBefore.reader} (${lostBy} dropped for it)`);
  if (bridgeStatus) L.say(`the bridge's status: ${bridgeStatus}`);
  L.say("OK (a stalled client loses frames; the other client, the solver and the bridge's memory are unaffected)");
}

L.runMain(main, async () => { for (const c of clients) c.close(); });
