// What the Node checks share (tests/foxglove-check, tests/console-check): reporting, the command line, and
// waiting for a condition. No npm dependency, so that each check package imports it by relative path; Node 18
// is enough.

// ---- reporting ----------------------------------------------------------------------------------------------

let prefix = "check";
/// The name a check's lines start with ("page_check: ...").
export const setPrefix = (p) => { prefix = p; };
export class CheckFailure extends Error {}
export class UsageError extends Error {}
/// Fails the check: runMain prints it and exits 1.
export const fail = (message) => { throw new CheckFailure(message); };
const started = Date.now();
/// A line of the check's report, with the seconds since the check started (for reading a slow run's log).
export const say = (message) => console.log(`${prefix}: ${message} (+${((Date.now() - started) / 1000).toFixed(1)} s)`);
const cleanups = [];
/// Registers a cleanup for runMain to call, newest first, however the check ends.
export const atCleanup = (fn) => cleanups.push(fn);
/// Runs `main`, printing "PREFIX: FAILED: why" and exiting 1 on a failed check (2 on a usage error), and
/// calling every cleanup registered with atCleanup (newest first), then `cleanup` if given, in every case. A
/// SIGTERM (ctest's timeout) fails the check after the cleanups.
export async function runMain(main, cleanup = null) {
  if (cleanup) cleanups.unshift(cleanup);
  let rc = 0;
  const onSignal = () => { console.error(`${prefix}: FAILED: interrupted`); process.exitCode = 1; };
  process.once("SIGTERM", onSignal);
  try {
    await main();
  } catch (e) {
    rc = e instanceof UsageError ? 2 : 1;
    console.error(`${prefix}: ${rc === 2 ? "" : "FAILED: "}${e instanceof CheckFailure || e instanceof UsageError ? e.message : e.stack}`);
  }
  while (cleanups.length) {
    try { await cleanups.pop()(); } catch (e) { console.error(`${prefix}: cleanup: ${e.message}`); }
  }
  process.exit(rc);
}

// ---- command line -------------------------------------------------------------------------------------------

/// --name VALUE options into an object; `spec` maps each name to {required, number, flag, default}.
export function parseArgs(argv, spec, usage) {
  const out = {};
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === "-h" || a === "--help") { console.log(usage); process.exit(0); }
    const name = a.startsWith("--") ? a.slice(2) : null;
    if (!name || !(name in spec)) throw new UsageError(`unknown argument '${a}'\n${usage}`);
    if (spec[name].flag) { out[name] = true; continue; }
    if (i + 1 >= argv.length) throw new UsageError(`--${name}: needs a value\n${usage}`);
    const v = argv[++i];
    if (spec[name].number) {
      const n = Number(v);
      if (!Number.isFinite(n) || v.trim() === "") throw new UsageError(`--${name}: expected a number, got '${v}'`);
      out[name] = n;
    } else out[name] = v;
  }
  for (const [name, s] of Object.entries(spec)) {
    if (s.required && !(name in out)) throw new UsageError(`--${name} is required\n${usage}`);
    if (!(name in out) && "default" in s) out[name] = s.default;
  }
  return out;
}

// ---- waiting --------------------------------------------------------------------------------------------------

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
/// Waits until `cond()` (sync or async) is truthy, polled every 50 ms, and returns its value; fails after
/// timeoutMs with "timed out after N s waiting for WHAT" and, if given, what detail() says then.
export async function waitFor(cond, timeoutMs, what, detail = null) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await cond();
    if (v) return v;
    if (Date.now() > end) {
      const d = detail ? `: ${await detail()}` : "";
      fail(`timed out after ${timeoutMs / 1000} s waiting for ${what}${d}`);
    }
    await sleep(50);
  }
}
