// The virtual hands that the keyboard/mouse and the gamepad drive (docs/operator.md has the controls).
// Two hands in the tracking frame (OpenVR's, as vpsc-input-mapper expects: x = the operator's right,
// y = up, z = towards the operator; metres, unit quaternions x, y, z, w): controller 0 = right hand =
// manipulator (clutch), controller 1 = left hand = camera (nudge, exploration). The page steps them on
// its 60 Hz timer; each step integrates the device's velocities over dt_s and gives both controllers as
// packet.js's encodeOperatorPacket takes them. Pure: no DOM; a step returns a new state, never changes
// the one passed in.
import {BUTTON_CLUTCH, BUTTON_NUDGE, BUTTON_EXPLORATION} from './packet.js';

/// Keyboard translation speed, m/s per axis (W/S, A/D, E/Q; nudge arrows and PageUp/PageDown).
export const KEYBOARD_SPEED_M_S = 0.20;
/// Mouse-drag rotation, rad per pixel (horizontal: yaw about tracking y, vertical: pitch about tracking x).
export const MOUSE_RAD_PER_PX = 0.005;
/// Turning rate of the left hand with the arrow keys / D-pad (exploration look-around), rad/s.
export const LOOK_RATE_RAD_S = 1.0;
/// The left hand's look-around turn is kept within this of its orientation at the last exploration press
/// (the mapper's exploration_full_scale_rad is 0.5: full look-around speed).
export const LOOK_LIMIT_RAD = 0.6;
/// Gamepad: full-stick translation speed, m/s; full-stick yaw/pitch rate, rad/s; radial deadzone.
export const GAMEPAD_SPEED_M_S = 0.25;
export const GAMEPAD_RATE_RAD_S = 1.5;
export const GAMEPAD_DEADZONE = 0.15;
/// The nudge offset (left hand from where N / LB was pressed) stays within this per axis, m (the mapper's
/// nudge_full_scale_m is 0.15: a full nudge) and returns to zero at NUDGE_RETURN_SPEED_M_S on release.
export const NUDGE_LIMIT_M = 0.15;
export const NUDGE_RETURN_SPEED_M_S = 0.5;
/// No hand moves faster than this between two steps, m/s: far below the mapper's max_hand_speed_m_s
/// (5 m/s), beyond which it takes the motion for a tracking glitch and disengages.
export const MAX_HAND_SPEED_M_S = 1.0;
/// A longer step (a stalled timer, a throttled tab) is integrated as this long, s: the hand never leaps.
export const MAX_STEP_S = 0.1;
/// Where the hands start, tracking frame, m (about where a seated operator holds controllers; only the
/// hands' motion matters to the mapper).
export const RIGHT_HAND_START = Object.freeze([0.2, 1.0, -0.3]);
export const LEFT_HAND_START = Object.freeze([-0.2, 1.0, -0.3]);

// ---- quaternions [x, y, z, w] ----
export function quatMultiply(a, b) {
  const [ax, ay, az, aw] = a, [bx, by, bz, bw] = b;
  return [aw * bx + ax * bw + ay * bz - az * by,
          aw * by - ax * bz + ay * bw + az * bx,
          aw * bz + ax * by - ay * bx + az * bw,
          aw * bw - ax * bx - ay * by - az * bz];
}
export function quatNormalize(q) {
  const n = Math.hypot(q[0], q[1], q[2], q[3]);
  return n > 0 && Number.isFinite(n) ? q.map((v) => v / n) : [0, 0, 0, 1];
}
/// The rotation by `angleRad` about the unit axis [x, y, z].
export function quatFromAxisAngle(axis, angleRad) {
  const s = Math.sin(angleRad / 2);
  return [axis[0] * s, axis[1] * s, axis[2] * s, Math.cos(angleRad / 2)];
}
/// `v` rotated by the unit quaternion `q`.
export function quatRotate(q, v) {
  const r = quatMultiply(quatMultiply(q, [v[0], v[1], v[2], 0]), [-q[0], -q[1], -q[2], q[3]]);
  return [r[0], r[1], r[2]];
}
/// `q` turned by `yawRad` about tracking y and `pitchRad` about tracking x (axes fixed in the tracking frame,
/// yaw applied last), kept unit.
export function turnAboutTrackingAxes(q, yawRad, pitchRad) {
  const pitch = quatFromAxisAngle([1, 0, 0], pitchRad), yaw = quatFromAxisAngle([0, 1, 0], yawRad);
  return quatNormalize(quatMultiply(yaw, quatMultiply(pitch, q)));
}

const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));
const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, s) => a.map((v) => v * s);

/// Limits the displacement `d` (m) over dt_s to MAX_HAND_SPEED_M_S.
function limitStep(d, dt_s) {
  const n = Math.hypot(...d), max = MAX_HAND_SPEED_M_S * dt_s;
  return n > max ? scale(d, max / n) : d;
}

/// The hands at the start: both tracked at their start positions, identity orientations, nothing pressed.
export function createHandsState() {
  return {
    right: {position: [...RIGHT_HAND_START], orientation: [0, 0, 0, 1]},
    left: {position: [...LEFT_HAND_START], orientation: [0, 0, 0, 1]},
    nudgeOffset: [0, 0, 0],    // m, tracking frame: the left hand pushed from its base while nudging
    look: [0, 0],              // rad: the left hand's yaw (about y) and pitch (about x) for the look-around
    explorationPending: 0,     // presses of the exploration toggle not yet sent
    explorationSentLast: false, // the previous packet had the exploration bit (a press needs a release first)
    previousToggleDown: false, // the gamepad's Y button at the previous step (its press edge)
    previousKeyXDown: false,   // the X key at the previous step (its press edge)
    buttons: [0, 0],           // the last step's buttons (right, left)
  };
}

/// The two controllers of `state` as encodeOperatorPacket takes them (tracking valid: the virtual hands
/// are always tracked).
export function handsControllers(state) {
  const leftOrientation = turnAboutTrackingAxes(state.left.orientation, state.look[0], state.look[1]);
  return [
    {trackingValid: true, buttons: state.buttons[0], position: [...state.right.position],
     orientation: [...state.right.orientation]},
    {trackingValid: true, buttons: state.buttons[1], position: add(state.left.position, state.nudgeOffset),
     orientation: leftOrientation},
  ];
}

/// Turns faster than this between two steps are cut to it, rad/s (a mouse or pointer glitch never spins
/// the end effector).
export const MAX_TURN_RATE_RAD_S = 2 * Math.PI;

/// The common part of a step: `rightVelocity` (m/s) moves the right hand; while `nudging`, `nudgeVelocity`
/// (m/s) pushes the left hand from its base (else the push returns); `rightTurn` [yaw, pitch] (rad) turns the
/// right hand; `lookRate` [yaw, pitch] (rad/s) turns the left hand; `togglePressed` queues an exploration
/// press. Every hand's step stays within MAX_HAND_SPEED_M_S.
function step(state, dt_s, {rightVelocity, rightTurn, nudging, nudgeVelocity, lookRate, clutch, togglePressed}) {
  const dt = clamp(Number.isFinite(dt_s) ? dt_s : 0, 0, MAX_STEP_S);
  const next = {...state, right: {...state.right}, left: {...state.left}};
  next.right.position = add(state.right.position, limitStep(scale(rightVelocity, dt), dt));
  let offset;
  if (nudging) {
    offset = add(state.nudgeOffset, scale(nudgeVelocity, dt)).map((v) => clamp(v, -NUDGE_LIMIT_M, NUDGE_LIMIT_M));
  } else {
    const n = Math.hypot(...state.nudgeOffset), back = NUDGE_RETURN_SPEED_M_S * dt;
    offset = n > back ? scale(state.nudgeOffset, 1 - back / n) : [0, 0, 0];
  }
  const offsetStep = limitStep(add(offset, scale(state.nudgeOffset, -1)), dt);
  next.nudgeOffset = add(state.nudgeOffset, offsetStep);
  const maxTurn = MAX_TURN_RATE_RAD_S * dt, turnNorm = Math.hypot(rightTurn[0], rightTurn[1]);
  const turn = turnNorm > maxTurn ? scale(rightTurn, maxTurn / turnNorm) : rightTurn;
  next.right.orientation = turnAboutTrackingAxes(state.right.orientation, turn[0], turn[1]);
  next.look = state.look.map((v, i) => clamp(v + lookRate[i] * dt, -LOOK_LIMIT_RAD, LOOK_LIMIT_RAD));
  next.explorationPending = state.explorationPending + (togglePressed ? 1 : 0);
  let exploration = 0;
  if (next.explorationPending > 0 && !state.explorationSentLast) {
    exploration = BUTTON_EXPLORATION;
    next.explorationPending -= 1;
    next.look = [0, 0];  // the look-around starts from here
  }
  next.explorationSentLast = exploration !== 0;
  next.buttons = [clutch ? BUTTON_CLUTCH : 0, (nudging ? BUTTON_NUDGE : 0) | exploration];
  return next;
}

const KEY_AXES = {  // KeyboardEvent.code -> tracking-frame direction of the right hand
  KeyW: [0, 0, -1], KeyS: [0, 0, 1], KeyA: [-1, 0, 0], KeyD: [1, 0, 0], KeyE: [0, 1, 0], KeyQ: [0, -1, 0],
};
const NUDGE_KEY_AXES = {  // while N is held, the left hand's push
  ArrowLeft: [-1, 0, 0], ArrowRight: [1, 0, 0], ArrowUp: [0, 1, 0], ArrowDown: [0, -1, 0],
  PageUp: [0, 0, -1], PageDown: [0, 0, 1],
};
/// Keys the keyboard path uses (KeyboardEvent.code); the page keeps their default actions from the browser.
export const HAND_KEYS = new Set([...Object.keys(KEY_AXES), ...Object.keys(NUDGE_KEY_AXES), 'Space', 'KeyN', 'KeyX']);

/// One step of the keyboard and mouse:
/// - `keysDown`: a Set of KeyboardEvent.code held now; `keysPressed` (optional): codes pressed (keydown, not a
///   repeat) since the previous step, so that a tap shorter than a step still toggles exploration;
/// - `mouseDelta`: {dx, dy} pixels dragged with the left button in the view since the previous step;
/// - Space = clutch; W/S -z/+z, A/D -x/+x, E/Q +y/-y at KEYBOARD_SPEED_M_S; drag right = yaw right (about -y),
///   drag up = pitch up (about +x) at MOUSE_RAD_PER_PX; N = nudge with the arrows (left/right, up/down) and
///   PageUp/PageDown (towards/away from the screen) pushing the left hand; X = one exploration press; the
///   arrows without N turn the left hand (yaw/pitch at LOOK_RATE_RAD_S) for the look-around.
/// Returns {state, controllers, active}: `active` is true when the keyboard or mouse gave any input.
export function stepKeyboardHands(state, keysDown, mouseDelta, dt_s, keysPressed = new Set()) {
  const sum = (axes) => Object.entries(axes).reduce((v, [code, d]) => (keysDown.has(code) ? add(v, d) : v), [0, 0, 0]);
  const nudging = keysDown.has('KeyN');
  const dx = Number.isFinite(mouseDelta?.dx) ? mouseDelta.dx : 0, dy = Number.isFinite(mouseDelta?.dy) ? mouseDelta.dy : 0;
  const arrows = (neg, pos) => (keysDown.has(pos) ? 1 : 0) - (keysDown.has(neg) ? 1 : 0);
  const look = nudging ? [0, 0] : [-arrows('ArrowLeft', 'ArrowRight') * LOOK_RATE_RAD_S,
                                   arrows('ArrowDown', 'ArrowUp') * LOOK_RATE_RAD_S];
  const next = step(state, dt_s, {
    rightVelocity: scale(sum(KEY_AXES), KEYBOARD_SPEED_M_S),
    nudgeVelocity: nudging ? scale(sum(NUDGE_KEY_AXES), KEYBOARD_SPEED_M_S) : [0, 0, 0],
    nudging,
    rightTurn: [-dx * MOUSE_RAD_PER_PX, -dy * MOUSE_RAD_PER_PX],
    lookRate: look,
    clutch: keysDown.has('Space'),
    togglePressed: keysPressed.has('KeyX') || (keysDown.has('KeyX') && !state.previousKeyXDown),
  });
  next.previousKeyXDown = keysDown.has('KeyX');
  const active = keysDown.size > 0 || keysPressed.size > 0 || dx !== 0 || dy !== 0;
  return {state: next, controllers: handsControllers(next), active};
}

/// `value` past a deadzone, rescaled so that the edge of the deadzone is 0 and full is 1.
function pastDeadzone(value) {
  const m = Math.abs(value);
  return m <= GAMEPAD_DEADZONE ? 0 : Math.sign(value) * Math.min(1, (m - GAMEPAD_DEADZONE) / (1 - GAMEPAD_DEADZONE));
}
/// A stick [x, y] with a radial deadzone: 0 inside, then rescaled from the deadzone's edge to 1.
export function radialDeadzone(x, y) {
  const m = Math.hypot(x, y);
  if (!(m > GAMEPAD_DEADZONE)) return [0, 0];
  const s = Math.min(1, (m - GAMEPAD_DEADZONE) / (1 - GAMEPAD_DEADZONE)) / m;
  return [x * s, y * s];
}
const axis = (pad, i) => { const v = pad?.axes?.[i]; return Number.isFinite(v) ? clamp(v, -1, 1) : 0; };
const buttonValue = (pad, i) => {
  const b = pad?.buttons?.[i];
  if (b === undefined || b === null) return 0;
  if (typeof b === 'number') return clamp(b, 0, 1);
  return Number.isFinite(b.value) && b.value > 0 ? clamp(b.value, 0, 1) : (b.pressed ? 1 : 0);
};
const pressed = (pad, i) => { const b = pad?.buttons?.[i]; return typeof b === 'object' && b !== null ? !!b.pressed : buttonValue(pad, i) > 0.5; };

/// Standard-mapping button indices (https://w3c.github.io/gamepad/#remapping).
export const GAMEPAD_BUTTONS = Object.freeze({
  Y: 3, LB: 4, RB: 5, LT: 6, RT: 7, DPAD_UP: 12, DPAD_DOWN: 13, DPAD_LEFT: 14, DPAD_RIGHT: 15,
});

/// One step of a gamepad (a Gamepad, or a snapshot {mapping: 'standard', axes: [..4], buttons: [{pressed,
/// value}, ..]}): left stick = right/forward (x, -z), RT up, LT down (GAMEPAD_SPEED_M_S full, deadzone
/// GAMEPAD_DEADZONE, radial for the sticks); right stick = yaw/pitch of the right hand (GAMEPAD_RATE_RAD_S
/// full: right = yaw right, up = pitch up); RB held = clutch; LB held = nudge (the translation then pushes
/// the left hand); Y = one exploration press (its press edge); the D-pad turns the left hand (look-around).
/// A pad whose mapping is not 'standard' gives no input. Returns {state, controllers, active}.
export function stepGamepadHands(state, gamepad, dt_s) {
  const standard = gamepad?.mapping === 'standard';
  const pad = standard ? gamepad : null;
  const [lx, ly] = radialDeadzone(axis(pad, 0), axis(pad, 1));
  const [rx, ry] = radialDeadzone(axis(pad, 2), axis(pad, 3));
  const up = pastDeadzone(buttonValue(pad, GAMEPAD_BUTTONS.RT)) - pastDeadzone(buttonValue(pad, GAMEPAD_BUTTONS.LT));
  const velocity = scale([lx, up, ly], GAMEPAD_SPEED_M_S);
  const nudging = pressed(pad, GAMEPAD_BUTTONS.LB);
  const dpad = (neg, pos) => (pressed(pad, pos) ? 1 : 0) - (pressed(pad, neg) ? 1 : 0);
  const rateDt = clamp(Number.isFinite(dt_s) ? dt_s : 0, 0, MAX_STEP_S);
  const toggleDown = pressed(pad, GAMEPAD_BUTTONS.Y);
  const next = step(state, dt_s, {
    rightVelocity: nudging ? [0, 0, 0] : velocity,  // LB: the left stick and triggers push the left hand
    nudgeVelocity: nudging ? velocity : [0, 0, 0],
    nudging,
    rightTurn: [-rx * GAMEPAD_RATE_RAD_S * rateDt, -ry * GAMEPAD_RATE_RAD_S * rateDt],
    lookRate: [-dpad(GAMEPAD_BUTTONS.DPAD_LEFT, GAMEPAD_BUTTONS.DPAD_RIGHT) * LOOK_RATE_RAD_S,
               dpad(GAMEPAD_BUTTONS.DPAD_DOWN, GAMEPAD_BUTTONS.DPAD_UP) * LOOK_RATE_RAD_S],
    clutch: pressed(pad, GAMEPAD_BUTTONS.RB),
    togglePressed: toggleDown && !state.previousToggleDown,
  });
  next.previousToggleDown = toggleDown;
  const anyButton = pad ? Array.from(pad.buttons ?? [], (_, i) => pressed(pad, i)).some(Boolean) : false;
  const active = lx !== 0 || ly !== 0 || rx !== 0 || ry !== 0 || up !== 0 || anyButton;
  return {state: next, controllers: handsControllers(next), active};
}

/// Every button released, the poses as they are (the packet the page sends when input stops; nothing
/// is sent after it). A queued exploration press is dropped.
export function releaseHands(state) {
  const next = {...state, buttons: [0, 0], explorationPending: 0, explorationSentLast: false};
  return {state: next, controllers: handsControllers(next)};
}

/// The buttons whose press edge means something by itself (the mapper toggles exploration on each press
/// edge of the left hand's bit), per controller [right, left]. A packet the page could not send (too much
/// unsent on the socket) must not lose one: its edges are kept and added to the next packet sent.
export const PRESS_EDGE_BITS = Object.freeze([0, BUTTON_EXPLORATION]);
export const NO_PRESS_EDGES = Object.freeze([0, 0]);

/// `pending` (press-edge bits per controller not yet sent) with those of `controllers`, a packet skipped.
export function keepPressEdges(pending, controllers) {
  return pending.map((bits, i) => bits | ((controllers[i]?.buttons ?? 0) & PRESS_EDGE_BITS[i]));
}

/// `controllers` with the `pending` press edges set: the packet actually sent (then pending is NO_PRESS_EDGES).
export function withPressEdges(controllers, pending) {
  return controllers.map((c, i) => (pending[i] ? {...c, buttons: c.buttons | pending[i]} : c));
}
