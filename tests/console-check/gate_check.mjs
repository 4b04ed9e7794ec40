// The latched safety gate as the operator sees it, and the page's two-step reset, in Debian's Chromium
// (headless, playwright-core) against a live graph (tests/integration/console_check.sh):
//   gate_check.mjs --url https://127.0.0.1:PORT --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR
//                  --run-dir GRAPH_RUN_DIR [--save-screenshot FILE.png]
// The gate is latched as tests/integration/test_faults.cpp latches it: the arms driven away from the scene's
// start (here from the page's keyboard), then vpsc-robot-sim killed (SIGKILL) and restarted from the command
// graph.sh ran (GRAPH_RUN_DIR/robot-sim.cmd): it comes up at the start configuration, a jump the gate latches
// on. Checks: body.gate-latched and #banner saying SAFETY GATE LATCHED with the reason; a viewer (a second
// context without control) cannot reset (its reset button is unavailable); the controller's "Reset safety
// gate..." asks for confirmation, "Cancel" sends nothing (still latched), "Confirm reset" clears the latch
// (body.gate-latched gone, the status's gate not latched). --save-screenshot keeps the latched page
// (docs/images/console-latched.png).
import { readFileSync, writeFileSync, openSync, mkdirSync } from "node:fs";
import { spawn } from "node:child_process";
import path from "node:path";
import {
  setPrefix, runMain, parseArgs, say, fail, sleep, waitFor, launchChromium, openConsole, takeControl, focusPage, atCleanup,
} from "./lib.mjs";

setPrefix("gate_check");
const usage = "usage: gate_check.mjs --url URL --token T --cert PEM --ca PEM --bag VPSC_BAG --out DIR --run-dir DIR [--save-screenshot FILE]";
const spec = {
  url: { required: true }, token: { required: true }, cert: { required: true }, ca: { required: true },
  bag: { required: true }, out: { required: true }, "run-dir": { required: true }, "console-pid": {}, "save-screenshot": {},
};

const gateStatus = (page) => page.evaluate(() => (window.vpscConsole.status && window.vpscConsole.status.gate) || null);
const bodyHas = (page, cls) => page.evaluate((c) => document.body.classList.contains(c), cls);

/// SIGKILLs the graph's vpsc-robot-sim and starts it again as graph.sh did (its .cmd, its environment), its
/// new pid in robot-sim.pid so that `graph.sh stop` stops it.
async function restartRobotSim(runDir) {
  const pidFile = path.join(runDir, "robot-sim.pid");
  const pid = Number(readFileSync(pidFile, "utf8").trim());
  if (!Number.isInteger(pid) || pid <= 1) fail(`${pidFile}: not a pid`);
  process.kill(pid, "SIGKILL");
  await waitFor(() => { try { process.kill(pid, 0); return false; } catch { return true; } }, 10000, `vpsc-robot-sim (pid ${pid}) gone after SIGKILL`);
  const env = { ...process.env };
  for (const line of readFileSync(path.join(runDir, "graph.env"), "utf8").split("\n")) {
    const m = /^([A-Z_]+)=(.*)$/.exec(line);
    if (m) env[m[1]] = m[2];
  }
  const [exe, ...argv] = readFileSync(path.join(runDir, "robot-sim.cmd"), "utf8").trim().split(/\s+/);
  const log = openSync(path.join(runDir, "robot-sim.restarted.log"), "a");
  const child = spawn(exe, argv, { env, stdio: ["ignore", log, log], detached: true });
  child.unref();
  writeFileSync(pidFile, `${child.pid}\n`);
  atCleanup(() => { try { process.kill(child.pid, "SIGTERM"); } catch { /* already stopped */ } });
  say(`vpsc-robot-sim killed (pid ${pid}) and restarted (pid ${child.pid})`);
}

async function main() {
  const args = parseArgs(process.argv.slice(2), spec, usage);
  mkdirSync(args.out, { recursive: true });
  const browser = await launchChromium(args.cert);
  const a = await openConsole(browser, { url: args.url, token: args.token, name: "operator A" });
  await waitFor(async () => { const g = await gateStatus(a.page); return g && g.state === "forwarding"; }, 30000,
    "the gate forwarding", async () => JSON.stringify(await gateStatus(a.page)));
  if (await bodyHas(a.page, "gate-latched")) fail("body.gate-latched while the gate forwards");
  await takeControl(a.page, "operator A");
  // Drive the manipulator away from the scene's start configuration.
  await focusPage(a.page);
  await a.page.keyboard.down("Space");
  await sleep(300);
  for (const key of ["KeyD", "KeyE"]) {
    await a.page.keyboard.down(key);
    await sleep(1200);
    await a.page.keyboard.up(key);
  }
  await a.page.keyboard.up("Space");
  await sleep(1500);  // the arms follow the goal

  await restartRobotSim(args["run-dir"]);
  await waitFor(() => bodyHas(a.page, "gate-latched"), 30000, "body.gate-latched after the arms' jump",
    async () => JSON.stringify(await gateStatus(a.page)));
  const banner = (await a.page.textContent("#banner")) || "";
  if (!/SAFETY GATE LATCHED/i.test(banner)) fail(`#banner reads '${banner}', expected 'SAFETY GATE LATCHED -- <reason>'`);
  if (!(await a.page.isVisible("#banner"))) fail("#banner is not visible while the gate is latched");
  const gate = await gateStatus(a.page);
  const reasons = [gate.lastViolation, gate.lastReason].filter((r) => r);
  if (reasons.length && !reasons.some((r) => banner.includes(r.slice(0, 20)))) {
    fail(`#banner '${banner}' gives neither of the gate's reasons '${reasons.join("', '")}'`);
  }
  const gateText = (await a.page.textContent("#gate")) || "";
  if (!/LATCHED/i.test(gateText)) fail(`#gate reads '${gateText}' while the gate is latched`);
  say(`gate latched: body.gate-latched, #banner '${banner.trim()}', #gate '${gateText.trim()}'`);
  if (args["save-screenshot"]) {
    await a.page.screenshot({ path: args["save-screenshot"] });
    say(`the latched console saved to ${args["save-screenshot"]}`);
  }

  // A viewer cannot reset.
  const b = await openConsole(browser, { url: args.url, token: args.token, name: "viewer B" });
  await waitFor(() => bodyHas(b.page, "gate-latched"), 10000, "the viewer's body.gate-latched too");
  const viewerCan = (await b.page.isVisible("#reset-gate")) && (await b.page.isEnabled("#reset-gate"));
  if (viewerCan) fail("a viewer (no control) is offered 'Reset safety gate...'");
  say("the viewer sees the latch and is not offered the reset");

  // The two-step reset: cancel first, then confirm.
  await a.page.click("#reset-gate");
  await waitFor(() => a.page.isVisible("#confirm-reset"), 5000, "#confirm-reset shown after 'Reset safety gate...'");
  if (!(await bodyHas(a.page, "gate-latched"))) fail("the latch cleared before the reset was confirmed");
  await a.page.click("#cancel-reset");
  await waitFor(async () => !(await a.page.isVisible("#confirm-reset")), 5000, "#confirm-reset hidden after Cancel");
  await sleep(1500);  // a reset sent on Cancel would have cleared the latch by now
  if (!(await bodyHas(a.page, "gate-latched"))) fail("Cancel reset the gate");
  await a.page.click("#reset-gate");
  await waitFor(() => a.page.isVisible("#confirm-reset"), 5000, "#confirm-reset shown again");
  await a.page.click("#confirm-reset");
  await waitFor(async () => !(await bodyHas(a.page, "gate-latched")), 30000, "body.gate-latched cleared after Confirm reset",
    async () => JSON.stringify(await gateStatus(a.page)));
  await waitFor(async () => { const g = await gateStatus(a.page); return g && !g.latched; }, 10000, "the status's gate not latched");
  await waitFor(async () => !(await bodyHas(b.page, "gate-latched")), 10000, "the viewer's latch cleared too");
  say(`reset confirmed: the latch cleared (gate '${(await gateStatus(a.page)).state}')`);
  say("every check passed");
}

runMain(main);
