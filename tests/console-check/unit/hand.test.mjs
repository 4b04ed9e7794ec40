// The virtual hands of the keyboard/mouse and gamepad paths (components/vpsc-console/web/hand.js).
import test from 'node:test';
import assert from 'node:assert/strict';
import {
  createHandsState, stepKeyboardHands, stepGamepadHands, releaseHands, quatRotate, RIGHT_HAND_START,
  LEFT_HAND_START, MAX_HAND_SPEED_M_S, NUDGE_LIMIT_M, GAMEPAD_SPEED_M_S, MOUSE_RAD_PER_PX,
} from '../../../components/vpsc-console/web/hand.js';
import {BUTTON_CLUTCH, BUTTON_NUDGE, BUTTON_EXPLORATION} from '../../../components/vpsc-console/web/packet.js';

const DT = 1 / 60;
const near = (actual, expected, tolerance, what) =>
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: ${actual}, expected ${expected} +- ${tolerance}`);
const keys = (...codes) => new Set(codes);
const noMouse = {dx: 0, dy: 0};

/// Steps the keyboard `steps` times with `keysDown` held; returns the last result.
function holdKeys(state, keysDown, steps, mouse = noMouse) {
  let r = {state};
  for (let i = 0; i < steps; ++i) r = stepKeyboardHands(r.state, keysDown, mouse, DT);
  return r;
}
/// A standard-mapping gamepad snapshot: `axes` [lx, ly, rx, ry], `held` {index: value}.
function pad(axes = [0, 0, 0, 0], held = {}) {
  const buttons = Array.from({length: 17}, (_, i) => ({pressed: (held[i] ?? 0) > 0.5, value: held[i] ?? 0}));
  return {mapping: 'standard', axes, buttons};
}

test('hands: W held for 1 s at 60 Hz moves the right hand 0.20 m along -z, nothing else', () => {
  const r = holdKeys(createHandsState(), keys('KeyW'), 60);
  const [x, y, z] = r.controllers[0].position;
  near(z - RIGHT_HAND_START[2], -0.20, 0.002, 'z');
  near(x, RIGHT_HAND_START[0], 1e-12, 'x');
  near(y, RIGHT_HAND_START[1], 1e-12, 'y');
  assert.deepEqual(r.controllers[1].position, [...LEFT_HAND_START]);
  assert.equal(r.controllers[0].buttons, 0, 'W alone presses no button');
  assert.ok(r.active);
});

test('hands: S, A, D, E, Q move along +z, -x, +x, +y, -y at 0.20 m/s', () => {
  const cases = {KeyS: [2, +1], KeyA: [0, -1], KeyD: [0, +1], KeyE: [1, +1], KeyQ: [1, -1]};
  for (const [code, [index, sign]] of Object.entries(cases)) {
    const p = holdKeys(createHandsState(), keys(code), 60).controllers[0].position;
    near(p[index] - RIGHT_HAND_START[index], sign * 0.20, 0.002, code);
  }
});

test('hands: clutch bit only while Space is held', () => {
  let r = holdKeys(createHandsState(), keys('Space', 'KeyD'), 3);
  assert.equal(r.controllers[0].buttons, BUTTON_CLUTCH);
  assert.equal(r.controllers[1].buttons & BUTTON_CLUTCH, 0, 'the clutch is the right hand\'s');
  r = stepKeyboardHands(r.state, keys('KeyD'), noMouse, DT);
  assert.equal(r.controllers[0].buttons, 0, 'Space released: clutch released');
  r = stepKeyboardHands(r.state, keys('Space'), noMouse, DT);
  assert.equal(r.controllers[0].buttons, BUTTON_CLUTCH);
});

test('hands: a horizontal drag yaws about tracking y, a vertical one pitches about tracking x', () => {
  const forward = [0, 0, -1];
  let r = stepKeyboardHands(createHandsState(), keys(), {dx: 20, dy: 0}, DT);  // 0.1 rad to the right
  let f = quatRotate(r.controllers[0].orientation, forward);
  near(f[0], Math.sin(20 * MOUSE_RAD_PER_PX), 1e-9, 'drag right: forward turns to +x');
  near(f[1], 0, 1e-12, 'drag right: no pitch');
  const up = quatRotate(r.controllers[0].orientation, [0, 1, 0]);
  near(up[1], 1, 1e-12, 'a yaw keeps the hand\'s up axis on tracking y');
  r = stepKeyboardHands(createHandsState(), keys(), {dx: 0, dy: -20}, DT);  // drag up
  f = quatRotate(r.controllers[0].orientation, forward);
  near(f[1], Math.sin(20 * MOUSE_RAD_PER_PX), 1e-9, 'drag up: forward turns up');
  near(f[0], 0, 1e-12, 'drag up: no yaw');
  assert.ok(r.active, 'a drag is input');
});

test('hands: the quaternion stays unit after 10^5 steps of mixed turning', () => {
  let state = createHandsState();
  let seed = 2021;
  const random = () => ((seed = (seed * 1664525 + 1013904223) >>> 0) / 2 ** 32) * 2 - 1;
  for (let i = 0; i < 100000; ++i) {
    state = stepKeyboardHands(state, keys(), {dx: 30 * random(), dy: 30 * random()}, DT).state;
    if (i % 3 === 0) state = stepGamepadHands(state, pad([0, 0, random(), random()]), DT).state;
  }
  const q = state.right.orientation;
  near(Math.hypot(...q), 1, 1e-12, '|q|');
});

test('hands: no hand ever moves faster than the limit between steps, far below the mapper\'s 5 m/s', () => {
  assert.ok(MAX_HAND_SPEED_M_S < 5);
  let state = createHandsState();
  let seed = 7;
  const random = () => ((seed = (seed * 1664525 + 1013904223) >>> 0) / 2 ** 32);
  const codes = ['KeyW', 'KeyS', 'KeyA', 'KeyD', 'KeyE', 'KeyQ', 'KeyN', 'ArrowLeft', 'ArrowUp', 'PageUp', 'Space'];
  for (let i = 0; i < 5000; ++i) {
    const dt = [DT, 0.001, 0.5, 3][Math.floor(random() * 4)];
    const before = stepKeyboardHands(state, keys(), noMouse, 0).controllers;
    const held = new Set(codes.filter(() => random() < 0.4));
    const r = i % 2 ? stepKeyboardHands(state, held, noMouse, dt)
                    : stepGamepadHands(state, pad([random() * 2 - 1, random() * 2 - 1, 0, 0],
                                                   {4: random() < 0.5 ? 1 : 0, 7: random()}), dt);
    for (const hand of [0, 1]) {
      const d = Math.hypot(...r.controllers[hand].position.map((v, k) => v - before[hand].position[k]));
      assert.ok(d <= MAX_HAND_SPEED_M_S * Math.min(dt, 0.1) + 1e-12, `hand ${hand} moved ${d} m in ${dt} s`);
    }
    state = r.state;
  }
});

test('hands: N held nudges the left hand with the arrows and PageUp/PageDown; it returns on release', () => {
  let r = holdKeys(createHandsState(), keys('KeyN', 'ArrowRight', 'PageUp'), 30);  // 0.5 s
  assert.equal(r.controllers[1].buttons, BUTTON_NUDGE);
  const p = r.controllers[1].position;
  near(p[0] - LEFT_HAND_START[0], 0.10, 0.002, 'ArrowRight: +x');
  near(p[2] - LEFT_HAND_START[2], -0.10, 0.002, 'PageUp: towards the screen (-z)');
  assert.deepEqual(r.controllers[0].position, [...RIGHT_HAND_START], 'the right hand stays');
  r = holdKeys(r.state, keys('KeyN', 'ArrowUp'), 120);
  near(r.controllers[1].position[1] - LEFT_HAND_START[1], NUDGE_LIMIT_M, 1e-12, 'the push stops at full scale');
  r = stepKeyboardHands(r.state, keys(), noMouse, DT);
  assert.equal(r.controllers[1].buttons, 0, 'N released: nudge released');
  r = holdKeys(r.state, keys(), 60);
  assert.deepEqual(r.controllers[1].position, [...LEFT_HAND_START], 'back at its start within a second');
});

test('hands: X is one packet with the exploration bit, then released; every press counts', () => {
  let r = stepKeyboardHands(createHandsState(), keys('KeyX'), noMouse, DT);
  assert.equal(r.controllers[1].buttons, BUTTON_EXPLORATION);
  r = holdKeys(r.state, keys('KeyX'), 10);
  assert.equal(r.controllers[1].buttons, 0, 'held: released after one packet');
  // Two taps within one step: two presses, each its own packet with a released one between.
  r = stepKeyboardHands(r.state, keys(), noMouse, DT);
  r = stepKeyboardHands(r.state, keys(), noMouse, DT, keys('KeyX'));
  const bits = [r.controllers[1].buttons];
  r = stepKeyboardHands(r.state, keys(), noMouse, DT, keys('KeyX'));
  bits.push(r.controllers[1].buttons);
  for (let i = 0; i < 3; ++i) bits.push((r = stepKeyboardHands(r.state, keys(), noMouse, DT)).controllers[1].buttons);
  assert.deepEqual(bits, [BUTTON_EXPLORATION, 0, BUTTON_EXPLORATION, 0, 0]);
});

test('hands: the arrows without N turn the left hand, within the look-around limit', () => {
  const r = holdKeys(createHandsState(), keys('ArrowLeft'), 20);  // 1/3 s at 1 rad/s
  const f = quatRotate(r.controllers[1].orientation, [0, 0, -1]);
  near(Math.atan2(-f[0], -f[2]), 1 / 3, 1e-9, 'yaw to the left');
  assert.equal(r.controllers[1].buttons, 0);
  const far = holdKeys(createHandsState(), keys('ArrowUp'), 600);
  const g = quatRotate(far.controllers[1].orientation, [0, 0, -1]);
  near(Math.asin(g[1]), 0.6, 1e-9, 'pitch stops at the limit');
});

test('gamepad: the left stick moves right/forward, the triggers up/down, with the radial deadzone', () => {
  let r = {state: createHandsState()};
  for (let i = 0; i < 60; ++i) r = stepGamepadHands(r.state, pad([1, 0, 0, 0]), DT);
  near(r.controllers[0].position[0] - RIGHT_HAND_START[0], GAMEPAD_SPEED_M_S, 0.003, 'full right: +x');
  r = {state: createHandsState()};
  for (let i = 0; i < 60; ++i) r = stepGamepadHands(r.state, pad([0, -1, 0, 0]), DT);
  near(r.controllers[0].position[2] - RIGHT_HAND_START[2], -GAMEPAD_SPEED_M_S, 0.003, 'stick forward: -z');
  r = {state: createHandsState()};
  for (let i = 0; i < 60; ++i) r = stepGamepadHands(r.state, pad([0, 0, 0, 0], {7: 1}), DT);
  near(r.controllers[0].position[1] - RIGHT_HAND_START[1], GAMEPAD_SPEED_M_S, 0.003, 'RT: up');
  r = stepGamepadHands(createHandsState(), pad([0, 0, 0, 0], {6: 1}), 0.1);
  assert.ok(r.controllers[0].position[1] < RIGHT_HAND_START[1], 'LT: down');
  r = stepGamepadHands(createHandsState(), pad([0.1, 0.1, 0.1, -0.1]), DT);  // |stick| 0.141 < 0.15
  assert.deepEqual(r.controllers[0].position, [...RIGHT_HAND_START], 'inside the deadzone: no motion');
  assert.deepEqual(r.controllers[0].orientation, [0, 0, 0, 1], 'inside the deadzone: no turn');
  assert.equal(r.active, false, 'a resting pad is not input');
  r = stepGamepadHands(createHandsState(), pad([0.2, 0, 0, 0]), 0.1);
  near(r.controllers[0].position[0] - RIGHT_HAND_START[0], (0.05 / 0.85) * GAMEPAD_SPEED_M_S * 0.1, 1e-12,
       'past the deadzone: rescaled from its edge');
});

test('gamepad: RB = clutch, LB = nudge with the left stick, Y = one exploration press, right stick turns', () => {
  let r = stepGamepadHands(createHandsState(), pad([0, 0, 0, 0], {5: 1}), DT);
  assert.equal(r.controllers[0].buttons, BUTTON_CLUTCH);
  for (let i = 0; i < 30; ++i) r = stepGamepadHands(r.state, pad([1, 0, 0, 0], {4: 1}), DT);
  assert.equal(r.controllers[1].buttons, BUTTON_NUDGE);
  assert.equal(r.controllers[0].buttons, 0, 'RB released');
  near(r.controllers[1].position[0] - LEFT_HAND_START[0], 0.5 * GAMEPAD_SPEED_M_S, 0.003, 'LB: the stick pushes the left hand');
  assert.deepEqual(r.controllers[0].position, [...RIGHT_HAND_START], 'LB: the right hand stays');
  const bits = [];
  for (const y of [1, 1, 1, 0, 1, 0]) bits.push((r = stepGamepadHands(r.state, pad([0, 0, 0, 0], {3: y}), DT)).controllers[1].buttons & BUTTON_EXPLORATION);
  assert.deepEqual(bits, [BUTTON_EXPLORATION, 0, 0, 0, BUTTON_EXPLORATION, 0]);
  r = {state: createHandsState()};
  for (let i = 0; i < 6; ++i) r = stepGamepadHands(r.state, pad([0, 0, 1, 0]), DT);  // 0.1 s at 1.5 rad/s
  const f = quatRotate(r.controllers[0].orientation, [0, 0, -1]);
  near(Math.atan2(f[0], -f[2]), 0.15, 1e-9, 'right stick right: yaw right');
  assert.equal(stepGamepadHands(createHandsState(), {mapping: '', axes: [1, 1, 1, 1], buttons: []}, DT).active,
               false, 'a pad without the standard mapping gives no input');
});

test('hands: release() releases every button and keeps the poses', () => {
  let r = holdKeys(createHandsState(), keys('Space', 'KeyN', 'KeyD', 'ArrowUp'), 10);
  const released = releaseHands(r.state);
  assert.deepEqual(released.controllers.map((c) => c.buttons), [0, 0]);
  assert.deepEqual(released.controllers.map((c) => c.position), r.controllers.map((c) => c.position));
  assert.deepEqual(released.controllers.map((c) => c.orientation), r.controllers.map((c) => c.orientation));
  assert.ok(released.controllers.every((c) => c.trackingValid));
  // A press queued but not sent is dropped by the release.
  r = stepKeyboardHands(createHandsState(), keys('KeyX'), noMouse, DT, keys('KeyX'));
  const afterRelease = releaseHands(stepKeyboardHands(r.state, keys(), noMouse, DT, keys('KeyX')).state);
  assert.equal(stepKeyboardHands(afterRelease.state, keys(), noMouse, DT).controllers[1].buttons, 0);
});

test('an exploration press on a skipped packet is kept until a packet is sent', async () => {
  const {keepPressEdges, withPressEdges, NO_PRESS_EDGES, PRESS_EDGE_BITS} = await import('../../../components/vpsc-console/web/hand.js');
  const {BUTTON_EXPLORATION, BUTTON_CLUTCH, BUTTON_NUDGE} = await import('../../../components/vpsc-console/web/packet.js');
  const pose = {trackingValid: true, position: [0, 1, 0], orientation: [0, 0, 0, 1]};
  const skipped = [{...pose, buttons: BUTTON_CLUTCH}, {...pose, buttons: BUTTON_EXPLORATION | BUTTON_NUDGE}];
  const pending = keepPressEdges(NO_PRESS_EDGES, skipped);
  assert.deepEqual(pending, [0, BUTTON_EXPLORATION]);  // only the press edge is kept, not the held buttons
  assert.deepEqual(keepPressEdges(pending, skipped), pending);  // a second skip: still one press
  const next = [{...pose, buttons: BUTTON_CLUTCH}, {...pose, buttons: 0}];  // the press already released
  const sent = withPressEdges(next, pending);
  assert.equal(sent[1].buttons, BUTTON_EXPLORATION);
  assert.equal(sent[0].buttons, BUTTON_CLUTCH);
  assert.equal(next[1].buttons, 0, 'the input is not changed in place');
  assert.equal(withPressEdges(next, NO_PRESS_EDGES)[1].buttons, 0);
  assert.equal(PRESS_EDGE_BITS[0], 0, 'the right hand has no toggle');
});
