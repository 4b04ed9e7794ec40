// What the overlay shows for each state of the status (components/vpsc-console/web/overlay.js).
import test from 'node:test';
import assert from 'node:assert/strict';
import {describeStatus} from '../../../components/vpsc-console/web/overlay.js';

/// A status as vpsc-console sends it, everything fine; `change` replaces whole parts.
function status(change = {}) {
  return {
    op: 'status', serverTimeNs: 1766400000000000000,
    mode: {mode: 'auto', recovering: false, returning: false, ageMs: 20},
    visibility: {visible: true, targetInView: true, clearFraction: 0.93, blocker: '', source: 'ray_cast', ageMs: 30},
    gate: {state: 'forwarding', latched: false, sending: true, initialized: true, holdingManipulator: false,
           holdingCamera: false, lastViolation: '', lastReason: '', forwarded: 1200, refused: 0, ageMs: 8},
    solver: {state: 'converged', message: '', solveMs: 2.41, eeErrorM: 0.0031, eeErrorRad: 0.0087,
             minClearanceM: 0.05, ageMs: 8},
    input: {engaged: true, inputAgeAtMapperMs: 12.5, ageMs: 9},
    mapper: {level: 'ok', message: 'following', ageMs: 300},
    latency: {medianMs: 24.2, p99Ms: 41.0, samples: 300},
    camera: {width: 640, height: 360, rateHz: 30, ageMs: 15},
    components: [{name: 'vpsc-solver', level: 'ok', message: '', ageMs: 100}],
    console: {clients: 1, controller: 1, accepted: 100, refused: {}},
    ...change,
  };
}
const NOW = 100000;
const fresh = (s, frameAgeMs = 45) => describeStatus(s, NOW, {statusReceivedAtMs: NOW - 50, linkOpen: true, frameAgeMs});

test('overlay: all well -- calm texts, no banner, no alarm flags', () => {
  const d = fresh(status());
  assert.equal(d.noLink, false);
  assert.equal(d.banner.level, null);
  assert.equal(d.banner.text, '');
  assert.equal(d.mode.text, 'Mode: AUTO');
  assert.match(d.visibility.text, /^Tool visible \(93% clear\)$/);
  assert.equal(d.gate.text, 'Gate forwarding');
  assert.equal(d.solver.text, 'Solver: converged (2.4 ms)');
  assert.equal(d.inputLink.text, 'Input: engaged, 12.5 ms at the mapper');
  assert.equal(d.inputLink.stale, false);
  assert.equal(d.eeError.text, 'EE error: 3.1 mm, 0.5°');
  assert.equal(d.latency.text, 'Latency: 24.2 ms median, 41.0 ms p99');
  assert.equal(d.frameAge.text, 'Frame: 45.0 ms old · 640×360 at 30 Hz');
  assert.equal(d.toolHidden, false);
  assert.equal(d.gateLatched, false);
  for (const part of ['mode', 'visibility', 'gate', 'solver', 'inputLink', 'frameAge']) assert.equal(d[part].level, 'ok', part);
});

test('overlay: modes, recovering and returning', () => {
  assert.equal(fresh(status({mode: {mode: 'nudge', recovering: false, returning: false, ageMs: 5}})).mode.text, 'Mode: NUDGE');
  assert.equal(fresh(status({mode: {mode: 'exploration', recovering: false, returning: false, ageMs: 5}})).mode.text,
               'Mode: EXPLORATION');
  const recovering = fresh(status({mode: {mode: 'auto', recovering: true, returning: false, ageMs: 5}})).mode;
  assert.equal(recovering.text, 'Mode: RECOVERING');
  assert.equal(recovering.level, 'warn');
  assert.equal(fresh(status({mode: {mode: 'auto', recovering: false, returning: true, ageMs: 5}})).mode.text, 'Mode: RETURNING');
});

test('overlay: a hidden tool is an alarm naming the blocker, in the banner', () => {
  const d = fresh(status({visibility: {visible: false, targetInView: true, clearFraction: 0.2, blocker: 'box_1',
                                       source: 'ray_cast', ageMs: 30}}));
  assert.equal(d.toolHidden, true);
  assert.equal(d.visibility.hidden, true);
  assert.equal(d.visibility.blocker, 'box_1');
  assert.equal(d.visibility.text, 'TOOL HIDDEN — blocked by box_1');
  assert.equal(d.visibility.level, 'alarm');
  assert.equal(d.banner.level, 'alarm');
  assert.deepEqual(d.banner.lines, ['TOOL HIDDEN — blocked by box_1']);
  const out = fresh(status({visibility: {visible: false, targetInView: false, clearFraction: 0, blocker: '', ageMs: 3}}));
  assert.equal(out.visibility.text, 'TOOL HIDDEN — out of the camera view');
});

test('overlay: a latched gate is an alarm with its reason, in the banner; holding is amber', () => {
  const d = fresh(status({gate: {state: 'latched', latched: true, sending: false, initialized: true,
                                 holdingManipulator: true, holdingCamera: true, lastViolation: 'velocity',
                                 lastReason: 'manipulator joint 3 speed 2.1 rad/s', forwarded: 10, refused: 1, ageMs: 8}}));
  assert.equal(d.gateLatched, true);
  assert.equal(d.gate.latched, true);
  // The kind and the gate's own words: 'velocity' alone would not tell the operator which arm or joint.
  assert.equal(d.gate.reason, 'velocity: manipulator joint 3 speed 2.1 rad/s');
  assert.equal(d.gate.text, 'SAFETY GATE LATCHED — velocity: manipulator joint 3 speed 2.1 rad/s');
  assert.equal(d.banner.level, 'alarm');
  assert.equal(d.banner.text, 'SAFETY GATE LATCHED — velocity: manipulator joint 3 speed 2.1 rad/s');
  const long = fresh(status({gate: {state: 'latched', latched: true, lastViolation: 'tracking', lastReason: 'm'.repeat(300),
                                    ageMs: 1}}));
  assert.equal(long.gate.reason, `tracking: ${'m'.repeat(79)}…`);  // the panel lists the whole reason
  const both = fresh(status({gate: {state: 'latched', latched: true, lastViolation: 'x', ageMs: 1},
                             visibility: {visible: false, targetInView: true, blocker: 'shelf', ageMs: 1}}));
  assert.deepEqual(both.banner.lines, ['SAFETY GATE LATCHED — x', 'TOOL HIDDEN — blocked by shelf']);
  const holding = fresh(status({gate: {state: 'holding', latched: false, holdingManipulator: true, holdingCamera: false,
                                       lastReason: 'commands stale', ageMs: 2}}));
  assert.equal(holding.gate.text, 'Gate holding manipulator — commands stale');
  assert.equal(holding.gate.level, 'warn');
  assert.equal(holding.banner.level, null);
});

test('overlay: the solver\'s states and their levels', () => {
  const solver = (state, message = '') => fresh(status({solver: {state, message, solveMs: 5, eeErrorM: 0.01, eeErrorRad: 0, ageMs: 1}})).solver;
  assert.equal(solver('budget_exhausted').level, 'warn');
  assert.equal(solver('in_collision', 'link 4 in box_1').text, 'Solver: in collision (5.0 ms) — link 4 in box_1');
  assert.equal(solver('in_collision').level, 'alarm');
  assert.equal(solver('inputs_stale').level, 'warn');
});

test('overlay: the input link is stale when not engaged or older than 250 ms at the mapper', () => {
  let d = fresh(status({input: {engaged: false, inputAgeAtMapperMs: 5, ageMs: 9},
                        mapper: {level: 'warn', message: 'not tracked', ageMs: 10}}));
  assert.equal(d.inputLink.stale, true);
  assert.equal(d.inputLink.text, 'Input: not engaged — not tracked');
  d = fresh(status({input: {engaged: true, inputAgeAtMapperMs: 251, ageMs: 9}}));
  assert.equal(d.inputLink.stale, true);
  assert.equal(d.inputLink.text, 'Input: engaged, 251 ms at the mapper — STALE');
  d = fresh(status({input: {engaged: true, inputAgeAtMapperMs: 249, ageMs: 9}}));
  assert.equal(d.inputLink.stale, false);
  assert.equal(fresh(status({input: null})).inputLink.text, 'Input: no data');
});

test('overlay: no status for 1 s, no status yet or a closed socket is NO LINK (grey banner)', () => {
  let d = describeStatus(status(), NOW, {statusReceivedAtMs: NOW - 1001, linkOpen: true, frameAgeMs: 40});
  assert.equal(d.noLink, true);
  assert.equal(d.banner.level, 'nolink');
  assert.equal(d.banner.text, 'NO LINK — no status for 1.0 s');
  d = describeStatus(status(), NOW, {statusReceivedAtMs: NOW - 999, linkOpen: true});
  assert.equal(d.noLink, false);
  d = describeStatus(status(), NOW, {statusReceivedAtMs: NOW, linkOpen: false});
  assert.equal(d.noLink, true);
  assert.equal(d.linkText, 'NO LINK — not connected to vpsc-console');
  d = describeStatus(null, NOW, {linkOpen: true});
  assert.equal(d.noLink, true);
  assert.equal(d.linkText, 'NO LINK — no status yet');
  assert.equal(d.mode.text, 'Mode: no data');
  assert.equal(d.gate.level, 'unknown');
  assert.equal(d.frameAge.text, 'Frame: none yet');
  // The last known alarms stay flagged under NO LINK.
  d = describeStatus(status({gate: {state: 'latched', latched: true, lastViolation: 'v', ageMs: 1}}), NOW,
                     {statusReceivedAtMs: NOW - 5000, linkOpen: true});
  assert.equal(d.gateLatched, true);
  assert.deepEqual(d.banner.lines, ['NO LINK — no status for 5.0 s', 'last known: SAFETY GATE LATCHED — v']);
});

test('overlay: stale parts say so; frame age, EE error, latency; components not ok are listed', () => {
  const d = fresh(status({gate: {state: 'forwarding', latched: false, ageMs: 2500},
                          latency: null, solver: {state: 'converged', solveMs: 1, eeErrorM: null, ageMs: 1},
                          components: [{name: 'vpsc-solver', level: 'ok'}, {name: 'vpsc-safety-gate', level: 'error', message: 'no commands'},
                                       {name: 'vpsc-camera-sim', level: 'warn', message: 'slow'}]}), 750);
  assert.equal(d.gate.text, 'Gate forwarding (stale: 2.5 s old)');
  assert.equal(d.gate.level, 'warn');
  assert.equal(d.latency.text, 'Latency: —');
  assert.equal(d.eeError.text, 'EE error: —');
  assert.equal(d.frameAge.stale, true);
  assert.equal(d.frameAge.text, 'Frame: 750 ms old · 640×360 at 30 Hz');
  assert.deepEqual(d.problems, [{text: 'vpsc-safety-gate: no commands', level: 'alarm'},
                                {text: 'vpsc-camera-sim: slow', level: 'warn'}]);
});

test('overlay: the mode is never stale by age (vpsc/mode is published only when it changes)', () => {
  const d = fresh(status({mode: {mode: 'auto', recovering: false, returning: false, ageMs: 120000}}));
  assert.equal(d.mode.text, 'Mode: AUTO');
  assert.equal(d.mode.level, 'ok');
});

test('a console with a new token: the banner says to open its URL, and the page reconnects seldom', async () => {
  const {reconnectPlan, TOKEN_CHANGED_TEXT, TOKEN_CHECK_AFTER_FAILURES, TOKEN_REJECTED_RETRY_MS} =
    await import('../../../components/vpsc-console/web/overlay.js');
  const d = describeStatus(null, 1000, {linkOpen: false, tokenRejected: true});
  assert.ok(d.noLink);
  assert.equal(d.banner.lines[0], TOKEN_CHANGED_TEXT);
  assert.match(d.banner.text, /access token changed: open the URL vpsc-console printed/);
  assert.doesNotMatch(describeStatus(null, 1000, {linkOpen: false}).banner.text, /token/);
  // Back-off as before; every TOKEN_CHECK_AFTER_FAILURES-th failure asks for "/" first, once.
  assert.deepEqual(reconnectPlan({failedConnects: 1, tokenRejected: false, delayMs: 500}),
                   {checkToken: false, waitMs: 500, nextDelayMs: 1000});
  assert.equal(reconnectPlan({failedConnects: 2, tokenRejected: false, delayMs: 8000}).nextDelayMs, 8000);
  const third = reconnectPlan({failedConnects: TOKEN_CHECK_AFTER_FAILURES, tokenRejected: false, delayMs: 2000});
  assert.equal(third.checkToken, true);
  assert.equal(reconnectPlan({failedConnects: TOKEN_CHECK_AFTER_FAILURES, tokenRejected: false, tokenChecked: true,
                              delayMs: 2000}).checkToken, false);
  assert.deepEqual(reconnectPlan({failedConnects: 7, tokenRejected: true, delayMs: 2000}),
                   {checkToken: false, waitMs: TOKEN_REJECTED_RETRY_MS, nextDelayMs: 2000});
});
