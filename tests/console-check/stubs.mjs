// Device stubs injected into the page before its own scripts run (playwright's addInitScript): a standard
// gamepad behind navigator.getGamepads(), and WebXR (navigator.xr, an immersive-vr session with two
// controllers, XRWebGLLayer, WebGLRenderingContext.makeXRCompatible) -- exactly the surface the console's
// design names (docs/operator.md), so that the page's gamepad and VR paths run in a headless Chromium with
// no device. The check drives them through window.__gamepadStub and window.__xrStub (page.evaluate).
// Each function below is serialised by playwright and runs in the page: it may use nothing from this module.

/// navigator.getGamepads() -> [one "standard" gamepad]; window.__gamepadStub.set({axes, pressed: {index:
/// value}}) changes its state (axes: [left x, left y, right x, right y], y down; buttons 0-16).
export function gamepadStub() {
  const buttons = Array.from({ length: 17 }, () => ({ pressed: false, touched: false, value: 0 }));
  const pad = {
    id: "vpsc test gamepad (STANDARD GAMEPAD)", index: 0, connected: true, mapping: "standard",
    axes: [0, 0, 0, 0], buttons, timestamp: performance.now(), vibrationActuator: null,
  };
  window.__gamepadStub = {
    pad,
    connected: true,
    set({ axes, pressed }) {
      if (axes) pad.axes = axes.slice();
      if (pressed) {
        for (const [i, v] of Object.entries(pressed)) {
          buttons[Number(i)] = { pressed: v > 0.5, touched: v > 0, value: v };
        }
      }
      pad.timestamp = performance.now();
    },
    release() { pad.axes = [0, 0, 0, 0]; buttons.forEach((_, i) => { buttons[i] = { pressed: false, touched: false, value: 0 }; }); },
    disconnect() { this.connected = false; pad.connected = false; },
  };
  // defineProperty, not assignment: the real API is on Navigator.prototype (an assignment to an accessor
  // without a setter is silently ignored).
  Object.defineProperty(navigator, "getGamepads", {
    configurable: true, value: () => [window.__gamepadStub.connected ? pad : null, null, null, null] });
}

/// WebXR with two scripted controllers. window.__xrStub:
///   sessions            how many sessions were requested
///   session             the current one (null before / after)
///   set(hand, {position:[x,y,z], orientation:[x,y,z,w], velocity:[vx,vy,vz] m/s, buttons:{index: value},
///               tracked: bool})   hand "right" | "left"; the stub moves the grip pose by the velocity each frame
///   frames              XR frames delivered
///   endSession()        ends the session as the browser would (the 'end' event)
export function xrStub() {
  const hands = {};
  for (const handedness of ["right", "left"]) {
    hands[handedness] = {
      position: [handedness === "right" ? 0.2 : -0.2, 1.0, -0.3], orientation: [0, 0, 0, 1], velocity: [0, 0, 0],
      tracked: true,
      source: {
        handedness, targetRayMode: "tracked-pointer", profiles: ["generic-trigger-squeeze-thumbstick"],
        gripSpace: { stub: `grip-${handedness}` }, targetRaySpace: { stub: `ray-${handedness}` },
        gamepad: {
          id: "", index: -1, connected: true, mapping: "xr-standard", axes: [0, 0, 0, 0], timestamp: 0,
          buttons: Array.from({ length: 6 }, () => ({ pressed: false, touched: false, value: 0 })),
        },
      },
    };
  }
  const stub = { sessions: 0, session: null, frames: 0, hands };
  window.__xrStub = stub;
  stub.set = (hand, { position, orientation, velocity, buttons, tracked }) => {
    const h = hands[hand];
    if (position) h.position = position.slice();
    if (orientation) h.orientation = orientation.slice();
    if (velocity) h.velocity = velocity.slice();
    if (tracked !== undefined) h.tracked = tracked;
    if (buttons) {
      for (const [i, v] of Object.entries(buttons)) {
        h.source.gamepad.buttons[Number(i)] = { pressed: v > 0.5, touched: v > 0, value: v };
      }
    }
  };

  class StubSession {
    constructor() {
      this.listeners = {};
      this.inputSources = [hands.right.source, hands.left.source];
      this.renderState = { baseLayer: null, depthNear: 0.1, depthFar: 1000, inlineVerticalFieldOfView: null };
      this.callbacks = new Map();
      this.nextId = 1;
      this.ended = false;
      this.lastTime = performance.now();
      this.visibilityState = "visible";
      this.environmentBlendMode = "opaque";
      this.timer = setInterval(() => this.tick(), 11);  // ~90 Hz, as a Vive
    }
    addEventListener(type, fn) { (this.listeners[type] = this.listeners[type] || []).push(fn); }
    removeEventListener(type, fn) { this.listeners[type] = (this.listeners[type] || []).filter((f) => f !== fn); }
    dispatch(type, event) {
      for (const fn of this.listeners[type] || []) fn(event);
      if (typeof this[`on${type}`] === "function") this[`on${type}`](event);
    }
    async requestReferenceSpace(type) {
      if (type !== "local-floor" && type !== "local" && type !== "viewer") throw new DOMException(`${type} not supported`, "NotSupportedError");
      return { stubReferenceSpace: type, getOffsetReferenceSpace() { return this; } };
    }
    updateRenderState(state) { Object.assign(this.renderState, state); }
    requestAnimationFrame(cb) { const id = this.nextId++; this.callbacks.set(id, cb); return id; }
    cancelAnimationFrame(id) { this.callbacks.delete(id); }
    tick() {
      if (this.ended) return;
      const now = performance.now();
      const dt = (now - this.lastTime) / 1000;
      this.lastTime = now;
      for (const h of Object.values(hands)) for (let k = 0; k < 3; k++) h.position[k] += h.velocity[k] * dt;
      const callbacks = [...this.callbacks.values()];
      this.callbacks.clear();
      const session = this;
      const frame = {
        session,
        getPose(space, ref) {
          const h = Object.values(hands).find((x) => x.source.gripSpace === space || x.source.targetRaySpace === space);
          if (!h || !h.tracked) return null;
          const [x, y, z] = h.position, [qx, qy, qz, qw] = h.orientation;
          return { transform: { position: { x, y, z, w: 1 }, orientation: { x: qx, y: qy, z: qz, w: qw } }, emulatedPosition: false };
        },
        getViewerPose() { return { views: [] }; },
      };
      stub.frames++;
      for (const cb of callbacks) {
        try { cb(now, frame); } catch (e) { console.error(`XR frame callback: ${e && e.stack}`); }
      }
    }
    async end() {
      if (this.ended) return;
      this.ended = true;
      clearInterval(this.timer);
      stub.session = null;
      this.dispatch("end", { session: this });
    }
  }
  stub.endSession = () => stub.session && stub.session.end();

  const xr = {
    async isSessionSupported(mode) { return mode === "immersive-vr"; },
    async requestSession(mode) {
      if (mode !== "immersive-vr") throw new DOMException(`${mode} not supported`, "NotSupportedError");
      stub.sessions++;
      stub.session = new StubSession();
      return stub.session;
    },
    addEventListener() {}, removeEventListener() {},
  };
  Object.defineProperty(navigator, "xr", { configurable: true, value: xr });
  window.XRWebGLLayer = class XRWebGLLayer {
    constructor(session, gl) {
      if (!session || !gl) throw new TypeError("XRWebGLLayer: session and context required");
      this.framebuffer = null;
      this.framebufferWidth = 1024;
      this.framebufferHeight = 1024;
      this.antialias = true;
      this.ignoreDepthValues = false;
    }
    getViewport() { return { x: 0, y: 0, width: 1024, height: 1024 }; }
    static getNativeFramebufferScaleFactor() { return 1; }
  };
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (C) C.prototype.makeXRCompatible = function makeXRCompatible() { return Promise.resolve(); };
  }
}
