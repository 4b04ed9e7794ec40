// WebXR for the console: the controllers' poses and buttons in the tracking frame, and the live view on a
// quad in the headset. The conversions are pure (importable from Node, unit tested); XrOperatorSession is
// the session loop (browser only: it is given navigator.xr and the rest; nothing here touches the DOM at
// import time).
//
// Frames: WebXR's `local-floor` (or `local`) reference space has x right, y up, z backwards (towards the
// viewer) as the operator faced at the session's start -- the tracking frame's axes (OpenVR's: x right, y up,
// z towards the operator) when the operator faces the screen. The yaw offset (rad, about +y) is the heading
// of "towards the screen" in the reference space; Recentre sets it to the controller's current heading, so
// that the way the operator points becomes "away from the operator, into the view" whatever way they faced
// when the session started. Tracking = Ry(-yawOffset) applied to the reference-space pose.
import {BUTTON_CLUTCH, BUTTON_NUDGE, BUTTON_EXPLORATION} from './packet.js';
import {quatMultiply, quatFromAxisAngle, quatRotate} from './hand.js';

/// xr-standard gamepad button indices (https://immersive-web.github.io/webxr-gamepads-module/#xr-standard-gamepad-mapping).
export const XR_BUTTONS = Object.freeze({TRIGGER: 0, SQUEEZE: 1, TOUCHPAD: 2, THUMBSTICK: 3, A_X: 4, B_Y: 5});
/// A quaternion whose norm is further than this from 1 is not a pose (lost tracking reported as garbage).
const UNIT_TOLERANCE = 1e-3;

const finiteArray = (a) => a.every((v) => typeof v === 'number' && Number.isFinite(v));

/// A WebXR pose's transform ({position: {x, y, z, w}, orientation: {x, y, z, w}}, reference space) ->
/// {valid, position: [x, y, z] m, orientation: [x, y, z, w]} in the tracking frame, turned by -yawOffsetRad
/// about +y. `valid` is false (position and orientation null) for a missing transform, a non-finite value or
/// a quaternion that is not unit: the packet then says tracking valid 0 and never carries a NaN.
export function xrPoseToTracking(transform, yawOffsetRad = 0) {
  const p = transform?.position, o = transform?.orientation;
  if (!p || !o) return {valid: false, position: null, orientation: null};
  const position = [p.x, p.y, p.z], orientation = [o.x, o.y, o.z, o.w];
  if (!finiteArray(position) || !finiteArray(orientation) || !Number.isFinite(yawOffsetRad))
    return {valid: false, position: null, orientation: null};
  const norm = Math.hypot(...orientation);
  if (Math.abs(norm - 1) > UNIT_TOLERANCE) return {valid: false, position: null, orientation: null};
  const turn = quatFromAxisAngle([0, 1, 0], -yawOffsetRad);
  const q = quatMultiply(turn, orientation.map((v) => v / norm));
  const n = Math.hypot(...q);
  return {valid: true, position: quatRotate(turn, position), orientation: q.map((v) => v / n)};
}

/// The heading of a controller held in `orientation` ([x, y, z, w], reference space or tracking frame):
/// its yaw about +y from -z (rad, in (-pi, pi]; positive = turned to the left). WebXR's grip space has x
/// across the palm (to the operator's right for either hand held naturally), so the heading is the
/// horizontal part of x turned a quarter to the front -- whatever the controller's pitch; with x vertical
/// (the controller rolled on its side) the grip's -z (along the handle, thumb side) is used instead.
export function headingYaw(orientation) {
  const x = quatRotate(orientation, [1, 0, 0]);
  if (Math.hypot(x[0], x[2]) > 1e-3) return Math.atan2(-x[2], x[0]);
  const f = quatRotate(orientation, [0, 0, -1]);
  return Math.atan2(-f[0], -f[2]);
}

const isPressed = (gamepad, i) => !!gamepad?.buttons?.[i]?.pressed;

/// The packet's button bits for one XR input source: right hand = squeeze (grip) -> clutch; left hand =
/// trigger -> nudge, A/X or the thumbstick press -> exploration (held: the mapper toggles on each press
/// edge). WebXR does not give pages the menu button (the browser keeps it), hence these.
export function xrButtonsToBits(handedness, gamepad) {
  if (handedness === 'right') return isPressed(gamepad, XR_BUTTONS.SQUEEZE) ? BUTTON_CLUTCH : 0;
  if (handedness === 'left')
    return (isPressed(gamepad, XR_BUTTONS.TRIGGER) ? BUTTON_NUDGE : 0) |
           (isPressed(gamepad, XR_BUTTONS.A_X) || isPressed(gamepad, XR_BUTTONS.THUMBSTICK) ? BUTTON_EXPLORATION : 0);
  return 0;
}

/// The right hand's thumbstick press: Recentre (the left one's is the exploration toggle).
export function xrRecentrePressed(inputSources) {
  return Array.from(inputSources ?? []).some((s) => s?.handedness === 'right' && isPressed(s.gamepad, XR_BUTTONS.THUMBSTICK));
}

/// One XR frame's controllers as encodeOperatorPacket takes them: `poses` {right, left}, each a WebXR pose
/// (or null when the frame has none), `buttons` {right, left} bits, `lastGood` {right, left} the last valid
/// tracking-frame poses (kept and returned updated). A hand without a valid pose is tracking valid 0 with its
/// last good pose (or the origin and identity), buttons as given.
export function xrControllers(poses, buttons, yawOffsetRad, lastGood) {
  const hand = (name) => {
    const t = xrPoseToTracking(poses?.[name]?.transform ?? null, yawOffsetRad);
    if (t.valid) lastGood[name] = {position: t.position, orientation: t.orientation};
    const pose = lastGood[name] ?? {position: [0, 0, 0], orientation: [0, 0, 0, 1]};
    return {trackingValid: t.valid, buttons: buttons?.[name] ?? 0, position: [...pose.position],
            orientation: [...pose.orientation]};
  };
  return [hand('right'), hand('left')];
}

/// Whether this browser offers immersive VR (false without WebXR, or when asking fails).
export async function xrSupported(xr) {
  if (!xr || typeof xr.isSessionSupported !== 'function') return false;
  try { return (await xr.isSessionSupported('immersive-vr')) === true; } catch { return false; }
}

// ---- the view quad (column-major 4x4 matrices, as WebGL takes them) ----
/// Translation `t`, yaw `yaw` about +y, scale sx, sy (the quad lies in its x-y plane, facing +z).
function quadModel(t, yaw, sx, sy) {
  const c = Math.cos(yaw), s = Math.sin(yaw);
  return new Float32Array([c * sx, 0, -s * sx, 0, 0, sy, 0, 0, s, 0, c, 0, t[0], t[1], t[2], 1]);
}

const VERTEX_SHADER = `
attribute vec2 corner;
uniform mat4 projection, view, model;
varying vec2 uv;
void main() { uv = vec2(corner.x + 0.5, 0.5 - corner.y); gl_Position = projection * view * model * vec4(corner, 0.0, 1.0); }`;
const FRAGMENT_SHADER = `
precision mediump float;
varying vec2 uv;
uniform sampler2D image;
uniform vec4 color;
uniform float textured;
void main() { gl_FragColor = textured > 0.5 ? texture2D(image, uv) : color; }`;

/// Draws the live view on a quad (QUAD_DISTANCE_M in front of the operator along the screen heading,
/// QUAD_WIDTH_M wide) into the session's XRWebGLLayer, with a red frame around it while `alarm`.
export const QUAD_DISTANCE_M = 2.0;
/// How long setUpView waits for gl.makeXRCompatible(), ms.
export const XR_COMPATIBLE_TIMEOUT_MS = 3000;
export const QUAD_WIDTH_M = 1.8;
class QuadRenderer {
  constructor(gl) {
    this.gl = gl;
    const compile = (type, source) => {
      const shader = gl.createShader(type);
      gl.shaderSource(shader, source);
      gl.compileShader(shader);
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(`XR view shader: ${gl.getShaderInfoLog(shader)}`);
      return shader;
    };
    const program = gl.createProgram();
    gl.attachShader(program, compile(gl.VERTEX_SHADER, VERTEX_SHADER));
    gl.attachShader(program, compile(gl.FRAGMENT_SHADER, FRAGMENT_SHADER));
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(`XR view program: ${gl.getProgramInfoLog(program)}`);
    this.program = program;
    this.buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffer);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-0.5, -0.5, 0.5, -0.5, -0.5, 0.5, 0.5, 0.5]), gl.STATIC_DRAW);
    this.texture = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, this.texture);
    for (const [k, v] of [[gl.TEXTURE_MIN_FILTER, gl.LINEAR], [gl.TEXTURE_MAG_FILTER, gl.LINEAR],
                          [gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE], [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE]])
      gl.texParameteri(gl.TEXTURE_2D, k, v);
    this.image = null;
    this.aspect = 16 / 9;
    this.loc = Object.fromEntries(['projection', 'view', 'model', 'image', 'color', 'textured']
      .map((n) => [n, gl.getUniformLocation(program, n)]));
    this.corner = gl.getAttribLocation(program, 'corner');
  }
  /// Uploads `image` (an ImageBitmap) when it is not the one already on the texture.
  setImage(image) {
    if (!image || image === this.image) return;
    const gl = this.gl;
    gl.bindTexture(gl.TEXTURE_2D, this.texture);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, image);
    this.image = image;
    if (image.width > 0 && image.height > 0) this.aspect = image.width / image.height;
  }
  /// Renders every view of `viewerPose` into `layer`; `centre` (m, reference space) and `yaw` place the quad.
  render(layer, viewerPose, centre, yaw, alarm) {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, layer.framebuffer ?? null);
    gl.clearColor(0.05, 0.05, 0.06, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const views = viewerPose?.views ?? [];
    if (views.length === 0) return;
    gl.useProgram(this.program);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffer);
    gl.enableVertexAttribArray(this.corner);
    gl.vertexAttribPointer(this.corner, 2, gl.FLOAT, false, 0, 0);
    const height = QUAD_WIDTH_M / this.aspect;
    const border = 0.06;
    views.forEach((view, i) => {
      if (!view?.projectionMatrix || !view?.transform?.inverse?.matrix) return;
      const vp = typeof layer.getViewport === 'function' ? layer.getViewport(view) : null;
      const width = layer.framebufferWidth / views.length;
      const viewport = vp ?? {x: i * width, y: 0, width, height: layer.framebufferHeight};
      gl.viewport(viewport.x, viewport.y, viewport.width, viewport.height);
      gl.uniformMatrix4fv(this.loc.projection, false, view.projectionMatrix);
      gl.uniformMatrix4fv(this.loc.view, false, view.transform.inverse.matrix);
      if (alarm) {  // the red frame: a larger red quad, drawn first (no depth test), the image over it
        gl.uniformMatrix4fv(this.loc.model, false, quadModel(centre, yaw, QUAD_WIDTH_M + 2 * border, height + 2 * border));
        gl.uniform1f(this.loc.textured, 0);
        gl.uniform4f(this.loc.color, 0.9, 0.05, 0.05, 1);
        gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      }
      gl.uniformMatrix4fv(this.loc.model, false, quadModel(centre, yaw, QUAD_WIDTH_M, height));
      gl.uniform1f(this.loc.textured, this.image ? 1 : 0);
      gl.uniform4f(this.loc.color, 0.2, 0.2, 0.22, 1);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, this.texture);
      gl.uniform1i(this.loc.image, 0);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
    });
  }
}

/// One immersive-vr session: per XR frame, the grip poses of the right and left input sources become one
/// packet's controllers (handed to `onControllers(controllers)`), and the live view is drawn.
///   options: xr (navigator.xr), XRWebGLLayer (the constructor), makeCanvas() -> a canvas for the WebGL context,
///   getImage() -> the newest ImageBitmap or null, getAlarm() -> true to frame the view in red,
///   onControllers(controllers), onVisibility(visible) (the headset's view hidden or blurred -- taken off, a
///   system menu -- and back: the page releases the buttons while hidden), onEnd() (the session ended, for any
///   reason: the page sends the release packet), log(text).
/// start() rejects when the browser refuses the session. Without WebGL the controllers still work (nothing is
/// drawn; log says so).
export class XrOperatorSession {
  constructor(options) {
    this.options = options;
    this.session = null;
    this.refSpace = null;
    this.refSpaceType = null;
    this.yawOffsetRad = 0;
    this.lastGood = {right: null, left: null};
    this.renderer = null;
    this.layer = null;
    this.frameHandle = null;
    this.recentreWasDown = false;
    this.recentreRequested = false;
    this.ended = false;
    this.framesSeen = 0;
    this.visible = true;
    this.onFrame = this.onFrame.bind(this);
  }

  async start() {
    const {xr} = this.options;
    const session = await xr.requestSession('immersive-vr', {optionalFeatures: ['local-floor']});
    this.session = session;
    session.addEventListener('end', () => this.finish());
    session.addEventListener('visibilitychange', () => {
      this.visible = session.visibilityState === undefined || session.visibilityState === 'visible';
      this.options.onVisibility?.(this.visible);
    });
    try {
      this.refSpace = await session.requestReferenceSpace('local-floor');
      this.refSpaceType = 'local-floor';
    } catch {
      this.refSpace = await session.requestReferenceSpace('local');
      this.refSpaceType = 'local';
    }
    if (this.ended) return;
    // The controllers never wait for the view: the frame loop first (a browser runs it once the layer is
    // set), then the WebGL layer.
    this.frameHandle = session.requestAnimationFrame(this.onFrame);
    await this.setUpView();
  }

  /// The WebGL context (made XR-compatible: at creation, and by makeXRCompatible within
  /// XR_COMPATIBLE_TIMEOUT_MS), the XRWebGLLayer and the quad renderer. Without them the controllers still
  /// work and nothing is drawn (log says why).
  async setUpView() {
    const {XRWebGLLayer, makeCanvas, log = () => {}} = this.options;
    try {
      const canvas = makeCanvas();
      const gl = canvas?.getContext?.('webgl', {xrCompatible: true}) ?? null;
      if (!gl) {
        log('WebXR: no WebGL context; the controllers work, the headset shows no view');
        return;
      }
      if (typeof gl.makeXRCompatible === 'function') {
        let timer;
        const timeout = new Promise((resolve) => { timer = setTimeout(() => resolve('timeout'), XR_COMPATIBLE_TIMEOUT_MS); });
        const outcome = await Promise.race([gl.makeXRCompatible().then(() => 'ok'), timeout]).finally(() => clearTimeout(timer));
        if (outcome === 'timeout') log('WebXR: makeXRCompatible did not answer; using the context made xrCompatible');
      }
      if (this.ended) return;
      this.layer = new XRWebGLLayer(this.session, gl);
      this.session.updateRenderState({baseLayer: this.layer});
      this.renderer = new QuadRenderer(gl);
    } catch (e) {
      log(`WebXR: the view cannot be drawn (${e.message}); the controllers work`);
      this.renderer = null;
    }
  }

  /// Makes the right controller's current heading (else the left's) "towards the screen" from the next frame.
  recentre() { this.recentreRequested = true; }

  onFrame(time, frame) {
    if (this.ended) return;
    const session = this.session;
    this.frameHandle = session.requestAnimationFrame(this.onFrame);
    this.framesSeen += 1;
    const poses = {right: null, left: null}, buttons = {right: 0, left: 0};
    const sources = Array.from(session.inputSources ?? []);
    for (const source of sources) {
      if (source?.handedness !== 'right' && source?.handedness !== 'left') continue;
      if (poses[source.handedness]) continue;  // the first source of each hand
      poses[source.handedness] = source.gripSpace ? frame.getPose(source.gripSpace, this.refSpace) ?? null : null;
      if (!poses[source.handedness]) poses[source.handedness] = {transform: null};
      buttons[source.handedness] = xrButtonsToBits(source.handedness, source.gamepad);
    }
    const recentreDown = xrRecentrePressed(sources);
    if ((recentreDown && !this.recentreWasDown) || this.recentreRequested) {
      const raw = [poses.right, poses.left].map((p) => xrPoseToTracking(p?.transform ?? null, 0)).find((t) => t.valid);
      if (raw) {
        this.yawOffsetRad = headingYaw(raw.orientation);
        this.recentreRequested = false;
      }
    }
    this.recentreWasDown = recentreDown;
    this.options.onControllers(xrControllers(poses, buttons, this.yawOffsetRad, this.lastGood));
    if (this.renderer && this.layer) {
      const viewerPose = frame.getViewerPose(this.refSpace);
      if (!viewerPose || !viewerPose.views || viewerPose.views.length === 0) return;
      this.renderer.setImage(this.options.getImage());
      const eye = this.refSpaceType === 'local-floor' ? 1.4 : 0;
      const y = this.yawOffsetRad;
      const centre = [-Math.sin(y) * QUAD_DISTANCE_M, eye, -Math.cos(y) * QUAD_DISTANCE_M];
      this.renderer.render(this.layer, viewerPose, centre, y, this.options.getAlarm());
    }
  }

  /// Ends the session (the 'end' event then finishes it).
  async end() {
    if (this.ended || !this.session) return;
    try { await this.session.end(); } finally { this.finish(); }
  }

  finish() {
    if (this.ended) return;
    this.ended = true;
    if (this.session && this.frameHandle !== null) this.session.cancelAnimationFrame(this.frameHandle);
    this.frameHandle = null;
    this.options.onEnd?.();
  }
}
