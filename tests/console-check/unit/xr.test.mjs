// WebXR reference space -> tracking frame, the heading for Recentre and the buttons
// (components/vpsc-console/web/xr.js).
import test from 'node:test';
import assert from 'node:assert/strict';
import {
  xrPoseToTracking, headingYaw, xrButtonsToBits, xrControllers, xrRecentrePressed, xrSupported, XrOperatorSession,
} from '../../../components/vpsc-console/web/xr.js';
import {quatFromAxisAngle, quatMultiply, quatRotate} from '../../../components/vpsc-console/web/hand.js';
import {BUTTON_CLUTCH, BUTTON_NUDGE, BUTTON_EXPLORATION, encodeOperatorPacket} from '../../../components/vpsc-console/web/packet.js';

const near = (a, b, tol, what) => assert.ok(Math.abs(a - b) <= tol, `${what}: ${a}, expected ${b} +- ${tol}`);
const nearVec = (a, b, tol, what) => a.forEach((v, i) => near(v, b[i], tol, `${what}[${i}]`));
const transform = (p, q) => ({position: {x: p[0], y: p[1], z: p[2], w: 1}, orientation: {x: q[0], y: q[1], z: q[2], w: q[3]}});
const DEG = Math.PI / 180;

test('xr: with no yaw offset the pose is kept (local-floor has the tracking frame\'s axes)', () => {
  const q = [0.1, -0.2, 0.3, Math.sqrt(1 - 0.14)];
  const t = xrPoseToTracking(transform([0.3, 1.2, -0.4], q), 0);
  assert.equal(t.valid, true);
  nearVec(t.position, [0.3, 1.2, -0.4], 1e-15, 'position');
  nearVec(t.orientation, q, 1e-15, 'orientation');
});

test('xr: yaw 90 deg maps a controller held towards the operator\'s left onto "towards the screen"', () => {
  // The screen is to the operator's left in the reference space (-x); the controller points there.
  const pointingLeft = quatFromAxisAngle([0, 1, 0], 90 * DEG);  // its -z turned from -z to -x
  nearVec(quatRotate(pointingLeft, [0, 0, -1]), [-1, 0, 0], 1e-12, 'the controller points to -x');
  near(headingYaw(pointingLeft), 90 * DEG, 1e-12, 'its heading');
  const t = xrPoseToTracking(transform([-0.5, 1.0, 0.0], pointingLeft), headingYaw(pointingLeft));
  nearVec(quatRotate(t.orientation, [0, 0, -1]), [0, 0, -1], 1e-12, 'pointing towards the screen (tracking -z)');
  nearVec(quatRotate(t.orientation, [0, 1, 0]), [0, 1, 0], 1e-12, 'up stays up');
  nearVec(t.position, [0, 1.0, -0.5], 1e-12, 'half a metre to the left is half a metre towards the screen');
  // A motion towards the screen in the room (-x) is -z in the tracking frame, a motion to the room's -z is +x.
  const a = xrPoseToTracking(transform([0, 0, 0], [0, 0, 0, 1]), 90 * DEG).position;
  const b = xrPoseToTracking(transform([0, 0, -0.1], [0, 0, 0, 1]), 90 * DEG).position;
  nearVec(b.map((v, i) => v - a[i]), [0.1, 0, 0], 1e-12, 'room -z is the operator\'s right');
});

test('xr: orientation is composed with the yaw (not replaced) and stays unit', () => {
  let seed = 21;
  const random = () => ((seed = (seed * 1664525 + 1013904223) >>> 0) / 2 ** 32) * 2 - 1;
  for (let i = 0; i < 1000; ++i) {
    const q = [random(), random(), random(), random()];
    const n = Math.hypot(...q);
    const unit = q.map((v) => v / n);
    const yaw = random() * Math.PI;
    const t = xrPoseToTracking(transform([random(), random(), random()], unit), yaw);
    near(Math.hypot(...t.orientation), 1, 1e-12, '|q|');
    const expected = quatMultiply(quatFromAxisAngle([0, 1, 0], -yaw), unit);
    const sign = Math.sign(expected[3] * t.orientation[3] + expected[0] * t.orientation[0]) || 1;
    nearVec(t.orientation, expected.map((v) => v * sign), 1e-12, 'Ry(-yaw) * q');
    // The controller's own pitch and roll survive: its axes turned only about y.
    const upBefore = quatRotate(unit, [0, 1, 0])[1], upAfter = quatRotate(t.orientation, [0, 1, 0])[1];
    near(upAfter, upBefore, 1e-12, 'the y component of the controller\'s up axis');
  }
});

test('xr: the heading ignores pitch and roll of the controller', () => {
  const heading = 30 * DEG;
  for (const pitch of [-60, -20, 0, 40, 80]) {
    const q = quatMultiply(quatFromAxisAngle([0, 1, 0], heading), quatFromAxisAngle([1, 0, 0], pitch * DEG));
    near(headingYaw(q), heading, 1e-12, `pitch ${pitch}`);
  }
  const rolled = quatMultiply(quatFromAxisAngle([0, 1, 0], heading), quatFromAxisAngle([0, 0, 1], 90 * DEG));
  near(headingYaw(rolled), heading, 1e-9, 'rolled onto its side: the handle\'s heading');
});

test('xr: a missing, NaN or non-unit pose is tracking valid 0 with the last good pose, never a NaN in a packet', () => {
  assert.equal(xrPoseToTracking(null, 0).valid, false);
  assert.equal(xrPoseToTracking(transform([NaN, 1, 0], [0, 0, 0, 1]), 0).valid, false);
  assert.equal(xrPoseToTracking(transform([0, 1, 0], [0, 0, NaN, 1]), 0).valid, false);
  assert.equal(xrPoseToTracking(transform([0, 1, 0], [0, 0, 0, 0]), 0).valid, false);
  assert.equal(xrPoseToTracking(transform([0, 1, 0], [0, 0, 0, 1.5]), 0).valid, false);
  assert.equal(xrPoseToTracking(transform([0, 1, 0], [0, 0, 0, 1]), NaN).valid, false);
  const lastGood = {right: null, left: null};
  let c = xrControllers({right: {transform: transform([0.1, 1, -0.2], [0, 0, 0, 1])}, left: null},
                        {right: BUTTON_CLUTCH, left: 0}, 0, lastGood);
  assert.equal(c[0].trackingValid, true);
  assert.equal(c[1].trackingValid, false, 'no left controller');
  assert.deepEqual(c[1].position, [0, 0, 0]);
  c = xrControllers({right: {transform: transform([NaN, NaN, NaN], [0, 0, 0, 1])}, left: null},
                    {right: BUTTON_CLUTCH, left: 0}, 0, lastGood);
  assert.equal(c[0].trackingValid, false);
  assert.deepEqual(c[0].position, [0.1, 1, -0.2], 'the last good pose');
  assert.equal(new Uint8Array(encodeOperatorPacket({sequence: 1, senderTimeNs: 1n, controllers: c}))[24], 0,
               'the packet encodes, tracking valid 0');
});

test('xr: xr-standard buttons -> bits: squeeze = clutch (right), trigger = nudge, A/X or stick = exploration (left)', () => {
  const pad = (...pressedIndices) => ({buttons: Array.from({length: 6}, (_, i) => ({pressed: pressedIndices.includes(i), value: 0}))});
  assert.equal(xrButtonsToBits('right', pad(1)), BUTTON_CLUTCH);
  assert.equal(xrButtonsToBits('right', pad(0, 3, 4)), 0, 'the right trigger, stick and A do not clutch');
  assert.equal(xrButtonsToBits('left', pad(0)), BUTTON_NUDGE);
  assert.equal(xrButtonsToBits('left', pad(4)), BUTTON_EXPLORATION);
  assert.equal(xrButtonsToBits('left', pad(3)), BUTTON_EXPLORATION);
  assert.equal(xrButtonsToBits('left', pad(1)), 0, 'the left squeeze does nothing');
  assert.equal(xrButtonsToBits('none', pad(0, 1, 3, 4)), 0);
  assert.equal(xrButtonsToBits('left', null), 0);
  assert.equal(xrRecentrePressed([{handedness: 'right', gamepad: pad(3)}]), true);
  assert.equal(xrRecentrePressed([{handedness: 'left', gamepad: pad(3)}]), false);
});

test('xr: xrSupported is false without WebXR or when asking fails', async () => {
  assert.equal(await xrSupported(undefined), false);
  assert.equal(await xrSupported({isSessionSupported: async () => true}), true);
  assert.equal(await xrSupported({isSessionSupported: async () => { throw new Error('no'); }}), false);
});

test('xr: the session loop sends a packet per frame from the grip poses, recentres, and ends with onEnd', async () => {
  const listeners = {};
  let pending = null, cancelled = null;
  const right = {handedness: 'right', gripSpace: 'right-grip',
                 gamepad: {buttons: [{pressed: false}, {pressed: true}, {pressed: false}, {pressed: false}]}};
  const left = {handedness: 'left', gripSpace: 'left-grip', gamepad: {buttons: [{pressed: true}]}};
  const pointingLeft = quatFromAxisAngle([0, 1, 0], 90 * DEG);
  const session = {
    inputSources: [right, left],
    renderState: {baseLayer: null},
    addEventListener: (type, f) => { listeners[type] = f; },
    requestReferenceSpace: async (type) => { if (type === 'local-floor') throw new Error('unsupported'); return {type}; },
    requestAnimationFrame: (f) => { pending = f; return 7; },
    cancelAnimationFrame: (h) => { cancelled = h; },
    updateRenderState: (s) => { session.renderState = s; },
    end: async () => { listeners.end?.(); },
  };
  const frame = {session, getPose: (space, ref) => (space === 'right-grip' ? {transform: transform([0, 1, 0], pointingLeft)} : null),
                 getViewerPose: () => ({views: []})};
  const sent = [];
  let ended = 0;
  const xr = new XrOperatorSession({
    xr: {requestSession: async (mode, init) => { assert.equal(mode, 'immersive-vr'); assert.deepEqual(init.optionalFeatures, ['local-floor']); return session; }},
    XRWebGLLayer: class {}, makeCanvas: () => null, getImage: () => null, getAlarm: () => false,
    onControllers: (c) => sent.push(c), onEnd: () => { ended += 1; }, log: () => {},
  });
  await xr.start();
  assert.equal(xr.refSpaceType, 'local', 'falls back to local');
  pending(0, frame);
  assert.equal(sent.length, 1);
  assert.equal(sent[0][0].buttons, BUTTON_CLUTCH);
  assert.equal(sent[0][1].buttons, BUTTON_NUDGE);
  assert.equal(sent[0][0].trackingValid, true);
  assert.equal(sent[0][1].trackingValid, false, 'no left pose this frame');
  xr.recentre();
  pending(16, frame);
  nearVec(quatRotate(sent[1][0].orientation, [0, 0, -1]), [0, 0, -1], 1e-12, 'recentred: towards the screen');
  await xr.end();
  assert.equal(ended, 1);
  assert.equal(cancelled, 7);
  const count = sent.length;
  pending(32, frame);
  assert.equal(sent.length, count, 'nothing after the end');
});
