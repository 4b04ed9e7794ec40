// What the console's overlay shows for a status message (docs/components/console.md, "status"): the texts,
// their levels and the alarm flags. Pure: no DOM, importable from Node; console.js puts the result on the
// page (#mode, #visibility, #gate, #solver, #input-link, #ee-error, #latency, #frame-age, #banner and the
// body classes tool-hidden, gate-latched, no-link).

/// No status for this long (ms, page clock) is no link: the view greys with "NO LINK".
export const STATUS_TIMEOUT_MS = 1000;
/// One part of the status older than this at the console (its ageMs) is shown as stale.
export const PART_STALE_MS = 1000;
/// The operator input's age at the mapper above this is a stale link (the mapper's input_timeout_s, 0.25 s).
export const INPUT_STALE_MS = 250;
/// A shown camera frame older than this is flagged (ms).
export const FRAME_STALE_MS = 500;

/// Levels, for the colours: 'ok' (calm), 'warn' (amber), 'alarm' (red), 'unknown' (grey: no data).
const finite = (v) => typeof v === 'number' && Number.isFinite(v);
const ms = (v) => (v >= 100 ? `${Math.round(v)} ms` : `${v.toFixed(1)} ms`);
const seconds = (vMs) => `${(vMs / 1000).toFixed(1)} s`;
const staleNote = (part) => (finite(part?.ageMs) && part.ageMs > PART_STALE_MS ? ` (stale: ${seconds(part.ageMs)} old)` : '');
/// The latched gate's reason is cut to this many characters in the strip and the banner.
const LATCH_REASON_CHARS = 80;
const isStale = (part) => finite(part?.ageMs) && part.ageMs > PART_STALE_MS;
const worse = (a, b) => { const order = ['ok', 'unknown', 'warn', 'alarm']; return order.indexOf(a) >= order.indexOf(b) ? a : b; };

function describeMode(mode) {
  if (!mode) return {text: 'Mode: no data', level: 'unknown'};
  const label = mode.recovering ? 'RECOVERING' : mode.returning ? 'RETURNING' : String(mode.mode ?? '?').toUpperCase();
  const level = mode.recovering || mode.returning ? 'warn' : 'ok';
  // vpsc/mode is latched and published only on a change: its age says how long the mode has held, never
  // that it is stale (the arbiter's own heartbeat, among the components, says whether it is alive).
  return {text: `Mode: ${label}`, level, label};
}

function describeVisibility(v) {
  if (!v) return {text: 'Tool: no data', level: 'unknown', hidden: false, blocker: ''};
  const blocker = typeof v.blocker === 'string' ? v.blocker : '';
  if (v.visible) {
    const clear = finite(v.clearFraction) ? ` (${Math.round(v.clearFraction * 100)}% clear)` : '';
    return {text: `Tool visible${clear}${staleNote(v)}`, level: isStale(v) ? 'warn' : 'ok', hidden: false, blocker: ''};
  }
  const why = v.targetInView === false ? 'out of the camera view' : blocker ? `blocked by ${blocker}` : 'blocked';
  return {text: `TOOL HIDDEN — ${why}${staleNote(v)}`, level: 'alarm', hidden: true, blocker, why};
}

function describeGate(g) {
  if (!g) return {text: 'Gate: no data', level: 'unknown', latched: false, reason: ''};
  // Latched: the kind and the start of the gate's own words (arm, joint, values) -- the kind alone
  // ("tracking") does not tell the operator what happened, the whole reason would cover the view (the panel's
  // component list has it in full).
  const clip = (t) => (t.length > LATCH_REASON_CHARS ? `${t.slice(0, LATCH_REASON_CHARS - 1).trimEnd()}…` : t);
  const latchedReason = [g.lastViolation, g.lastReason].filter((t) => typeof t === 'string' && t).map(clip)
    .join(': ');
  const reason = (g.latched || g.state === 'latched' ? latchedReason : g.lastReason || '') || '';
  if (g.latched || g.state === 'latched')
    return {text: `SAFETY GATE LATCHED — ${reason || 'no reason given'}${staleNote(g)}`, level: 'alarm', latched: true,
            reason};
  if (g.state === 'holding') {
    const held = [g.holdingManipulator && 'manipulator', g.holdingCamera && 'camera'].filter(Boolean).join(' and ');
    return {text: `Gate holding${held ? ` ${held}` : ''}${reason ? ` — ${reason}` : ''}${staleNote(g)}`, level: 'warn',
            latched: false, reason};
  }
  if (g.state === 'forwarding')
    return {text: `Gate forwarding${staleNote(g)}`, level: isStale(g) ? 'warn' : 'ok', latched: false, reason};
  return {text: `Gate ${g.state ?? '?'}${reason ? ` — ${reason}` : ''}${staleNote(g)}`, level: 'warn', latched: false, reason};
}

const SOLVER_LEVELS = {
  converged: 'ok', budget_exhausted: 'warn', waiting: 'warn', inputs_stale: 'warn', collision_held: 'warn',
  invalid_goal: 'alarm', optimizer_failed: 'alarm', in_collision: 'alarm',
};
function describeSolver(s) {
  if (!s) return {text: 'Solver: no data', level: 'unknown'};
  const level = SOLVER_LEVELS[s.state] ?? 'warn';
  const time = finite(s.solveMs) ? ` (${ms(s.solveMs)})` : '';
  const message = level !== 'ok' && s.message ? ` — ${s.message}` : '';
  return {text: `Solver: ${String(s.state ?? '?').replace(/_/g, ' ')}${time}${message}${staleNote(s)}`,
          level: isStale(s) ? worse(level, 'warn') : level};
}

function describeInput(input, mapper) {
  const mapperNote = mapper && mapper.level && mapper.level !== 'ok' && mapper.message ? ` — ${mapper.message}` : '';
  if (!input) return {text: `Input: no data${mapperNote}`, level: 'unknown', stale: true};
  const age = finite(input.inputAgeAtMapperMs) ? input.inputAgeAtMapperMs : null;
  if (!input.engaged) return {text: `Input: not engaged${mapperNote}${staleNote(input)}`, level: 'warn', stale: true};
  const stale = age === null || age > INPUT_STALE_MS || isStale(input);
  return {text: `Input: engaged, ${age === null ? '?' : ms(age)} at the mapper${stale ? ' — STALE' : ''}${staleNote(input)}`,
          level: stale ? 'warn' : 'ok', stale};
}

function describeEeError(s) {
  if (!s || !finite(s.eeErrorM)) return {text: 'EE error: —', level: 'unknown'};
  const deg = finite(s.eeErrorRad) ? `, ${(s.eeErrorRad * 180 / Math.PI).toFixed(1)}°` : '';
  return {text: `EE error: ${(s.eeErrorM * 1000).toFixed(1)} mm${deg}`, level: 'ok'};
}

function describeLatency(l) {
  if (!l || !finite(l.medianMs) || !(l.samples > 0)) return {text: 'Latency: —', level: 'unknown'};
  return {text: `Latency: ${ms(l.medianMs)} median, ${finite(l.p99Ms) ? ms(l.p99Ms) : '?'} p99`, level: 'ok'};
}

function describeFrame(frameAgeMs, camera) {
  const size = camera && finite(camera.width) ? ` · ${camera.width}×${camera.height}` +
               (finite(camera.rateHz) ? ` at ${camera.rateHz.toFixed(0)} Hz` : '') : '';
  if (!finite(frameAgeMs)) return {text: `Frame: none yet${size}`, level: 'unknown', stale: true};
  const stale = frameAgeMs > FRAME_STALE_MS;
  return {text: `Frame: ${ms(Math.max(0, frameAgeMs))} old${size}`, level: stale ? 'warn' : 'ok', stale};
}

/// Shown (banner and messages) when the console answers the page itself with 401: it was restarted with a new
/// token, which this browser's cookie does not carry.
export const TOKEN_CHANGED_TEXT = "NO LINK — the console's access token changed: open the URL vpsc-console printed";
/// WebSocket connections in a row that failed before the page asks for "/" to see whether the token changed.
export const TOKEN_CHECK_AFTER_FAILURES = 3;
/// With the token refused, reconnect this seldom (the operator must open the new URL anyway), ms.
export const TOKEN_REJECTED_RETRY_MS = 60000;

/// When to reconnect after a failed or closed connection: `failedConnects` (in a row, none opened),
/// `tokenRejected` (the last check of "/" got 401), `tokenChecked` (that check was just made for this
/// failure), `delayMs` (the current back-off), `maxDelayMs`. Returns {checkToken (ask for "/" first, then ask
/// again with tokenChecked), waitMs, nextDelayMs}.
export function reconnectPlan({failedConnects, tokenRejected, tokenChecked = false, delayMs, maxDelayMs = 8000}) {
  if (tokenRejected) return {checkToken: false, waitMs: TOKEN_REJECTED_RETRY_MS, nextDelayMs: delayMs};
  const checkToken = !tokenChecked && failedConnects > 0 && failedConnects % TOKEN_CHECK_AFTER_FAILURES === 0;
  return {checkToken, waitMs: delayMs, nextDelayMs: Math.min(maxDelayMs, delayMs * 2)};
}

/// `status`: the last status message (null before the first); `nowMs`: the page's clock now, ms
/// (performance.now()); options: `statusReceivedAtMs` (the page's clock when `status` arrived), `linkOpen`
/// (the WebSocket is open), `frameAgeMs` (the shown frame's age, ms, or null), `tokenRejected` (the console
/// answered the page with 401: its token changed; the banner says to open the URL it printed).
/// Returns {noLink, linkText, mode, visibility, gate, solver, inputLink, eeError, latency, frameAge,
/// problems (components not ok, as texts), toolHidden, gateLatched, banner: {text, lines, level:
/// 'alarm' | 'nolink' | null}}; each part is {text, level, ...}.
export function describeStatus(status, nowMs,
                               {statusReceivedAtMs = null, linkOpen = false, frameAgeMs = null, tokenRejected = false} = {}) {
  const silentMs = finite(statusReceivedAtMs) ? nowMs - statusReceivedAtMs : Infinity;
  const noLink = !linkOpen || !status || silentMs > STATUS_TIMEOUT_MS;
  const linkText = !linkOpen && tokenRejected ? TOKEN_CHANGED_TEXT
                 : !linkOpen ? 'NO LINK — not connected to vpsc-console'
                 : !status ? 'NO LINK — no status yet'
                 : silentMs > STATUS_TIMEOUT_MS ? `NO LINK — no status for ${seconds(silentMs)}`
                 : 'Link: OK';
  const s = status ?? {};
  const visibility = describeVisibility(s.visibility);
  const gate = describeGate(s.gate);
  const problems = (Array.isArray(s.components) ? s.components : [])
    .filter((c) => c && c.level && c.level !== 'ok')
    .map((c) => ({text: `${c.name}: ${c.message || c.level}`, level: c.level === 'error' ? 'alarm' : 'warn'}));
  const lines = [];
  let level = null;
  if (noLink) { lines.push(linkText); level = 'nolink'; }
  const lastKnown = noLink ? 'last known: ' : '';  // the alarms stay shown, marked as old news
  if (gate.latched) { lines.push(lastKnown + gate.text); level = level ?? 'alarm'; }
  if (visibility.hidden) { lines.push(lastKnown + visibility.text); level = level ?? 'alarm'; }
  return {
    noLink, linkText,
    mode: describeMode(s.mode),
    visibility,
    gate,
    solver: describeSolver(s.solver),
    inputLink: describeInput(s.input, s.mapper),
    eeError: describeEeError(s.solver),
    latency: describeLatency(s.latency),
    frameAge: describeFrame(frameAgeMs, s.camera),
    problems,
    toolHidden: visibility.hidden,
    gateLatched: gate.latched,
    banner: {text: lines.join('\n'), lines, level},
  };
}
