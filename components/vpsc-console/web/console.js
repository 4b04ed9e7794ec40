// The operator console page (docs/operator.md for the operator, docs/components/console.md for the protocol):
// the WebSocket to vpsc-console (subprotocol vpsc.console.v1), the live view, the status overlay, control
// and the safety-gate reset, and the hand input (keyboard and mouse, gamepad, WebXR) sent as 156-byte
// operator-input packets. Figures for the tests and the benchmark are kept on window.vpscConsole.
import {encodeOperatorPacket} from './packet.js';
import {createHandsState, stepKeyboardHands, stepGamepadHands, releaseHands, HAND_KEYS, NO_PRESS_EDGES,
        keepPressEdges, withPressEdges} from './hand.js';
import {describeStatus, FRAME_STALE_MS, reconnectPlan, TOKEN_CHANGED_TEXT} from './overlay.js';
import {xrSupported, XrOperatorSession} from './xr.js';

const PROTOCOL = 'vpsc.console.v1';
const PING_PERIOD_MS = 2000;
const CLOCK_SAMPLES = 10;          // pongs kept; the one of least round trip gives the clock offset
const INPUT_PERIOD_MS = 1000 / 60; // keyboard and gamepad packets
const OVERLAY_PERIOD_MS = 100;
const RECONNECT_FIRST_MS = 500, RECONNECT_MAX_MS = 8000;
const RESET_CONFIRM_TIMEOUT_MS = 10000;
const FRAME_AGES_KEPT = 300;
const MAX_NAME_CHARS = 40;
const NAME_STORAGE_KEY = 'vpsc-console.operator-name';
/// Input packets are skipped (not queued) while this much is unsent on the socket: a backed-up link must not
/// deliver old poses late.
const MAX_BUFFERED_BYTES = 16 * 1024;
const FRAME_HEADER_BYTES = 44;
const FRAME_MAGIC = 0x46435056;  // "VPCF" read little-endian

const $ = (id) => document.getElementById(id);
const wallNowMs = () => performance.timeOrigin + performance.now();

/// The figures the browser tests and the benchmark read.
const figures = {
  framesShown: 0, framesDropped: 0, framesRefused: 0, lastFrameAgeMs: null, frameAgesMs: [],
  packetsSent: 0, packetsSkipped: 0, controlling: false, status: null, socketState: 'connecting',
  device: 'none', inputActive: false, clientId: null, clockOffsetMs: null, clockRttMs: null,
  controlHolder: null, lastRefused: null, lastMessage: null, xrActive: false, sequenceStart: null,
};
window.vpscConsole = figures;

// ---- the token: the cookie carries it after the first load; keep it out of the address bar and history ----
function stripTokenFromAddress() {
  const url = new URL(window.location.href);
  if (!url.searchParams.has('token')) return;
  url.searchParams.delete('token');
  window.history.replaceState(null, '', url.pathname + url.search + url.hash);
}

// ---- messages shown to the operator (refusals, errors) ----
function showMessage(text, level = 'warn') {
  figures.lastMessage = text;
  const list = $('messages');
  if (!list) return;
  const item = document.createElement('li');
  item.textContent = `${new Date().toLocaleTimeString()} ${text}`;
  item.dataset.level = level;
  list.prepend(item);
  while (list.children.length > 6) list.lastChild.remove();
}

// ---- the operator's name ----
/// The console takes 1 to 40 code points without control characters, line separators, format characters
/// (zero-width, bidirectional, soft hyphen, BOM, ...), spaces other than the ASCII one or Hangul fillers: a
/// name must show as what it is. Anything else is dropped here rather than refused there.
const NOT_IN_NAME = /[\p{Cc}\p{Cf}\p{Zl}\p{Zp}\u00a0\u1680\u2000-\u200a\u202f\u205f\u3000\u115f\u1160\u3164\uffa0]/u;
function allowedInName(c) { return !NOT_IN_NAME.test(c); }
function cleanName(text) {
  return Array.from(Array.from(String(text ?? '')).filter(allowedInName).join('').trim())
    .slice(0, MAX_NAME_CHARS).join('');
}
function operatorName() { return cleanName($('operator-name').value); }

// ---- the socket ----
let socket = null;
let reconnectDelayMs = RECONNECT_FIRST_MS;
let reconnectTimer = null;
let failedConnects = 0;     // connections in a row that closed without opening
let tokenRejected = false;  // GET / answered 401: the console's token is not this browser's cookie
let pingTimer = null;
const clockSamples = [];  // {rttMs, offsetMs}: console clock - page clock
let statusReceivedAtMs = null;

function send(message) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
}

function connect() {
  reconnectTimer = null;
  const scheme = window.location.protocol === 'https:' ? 'wss' : 'ws';
  figures.socketState = 'connecting';
  let ws;
  try {
    ws = new WebSocket(`${scheme}://${window.location.host}/ws`, PROTOCOL);
  } catch (e) {
    showMessage(`cannot open the WebSocket: ${e.message}`, 'alarm');
    scheduleReconnect();
    return;
  }
  ws.binaryType = 'arraybuffer';
  socket = ws;
  ws.addEventListener('open', () => {
    if (socket !== ws) return;
    if (ws.protocol !== PROTOCOL) {
      showMessage(`the console answered with subprotocol '${ws.protocol}', expected ${PROTOCOL}`, 'alarm');
      ws.close(1002, 'wrong subprotocol');
      return;
    }
    figures.socketState = 'open';
    reconnectDelayMs = RECONNECT_FIRST_MS;
    failedConnects = 0;
    tokenRejected = false;
    const name = operatorName();
    if (name) send({op: 'hello', name});
    sendPing();
    pingTimer = setInterval(sendPing, PING_PERIOD_MS);
    refresh();
  });
  ws.addEventListener('message', (event) => { if (socket === ws) onMessage(event.data); });
  let opened = false;
  ws.addEventListener('open', () => { opened = true; });
  ws.addEventListener('close', (event) => {
    if (socket !== ws) return;
    socket = null;
    if (!opened) failedConnects += 1;
    figures.socketState = 'closed';
    clearInterval(pingTimer);
    stopInput('the link closed', {sendRelease: false});
    setControl(null, false);
    if (event.code === 1008 || event.code === 1002) showMessage(`the console closed the link: ${event.reason || event.code}`, 'alarm');
    scheduleReconnect();
    refresh();
  });
  ws.addEventListener('error', () => { /* the close event follows and reconnects */ });
}

function scheduleReconnect() {
  if (reconnectTimer !== null) return;
  const plan = reconnectPlan({failedConnects, tokenRejected, delayMs: reconnectDelayMs, maxDelayMs: RECONNECT_MAX_MS});
  if (plan.checkToken) {
    // A WebSocket refused at the handshake shows the page no status code: ask for the page itself (same
    // origin, the cookie) to tell a changed token (401) from a console that is down.
    reconnectTimer = -1;  // no other reconnect meanwhile
    fetch('/', {method: 'HEAD', credentials: 'same-origin', cache: 'no-store'})
      .then((r) => { tokenRejected = r.status === 401; })
      .catch(() => { tokenRejected = false; })
      .finally(() => {
        reconnectTimer = null;
        if (tokenRejected) showMessage(TOKEN_CHANGED_TEXT, 'alarm');
        scheduleAfter(reconnectPlan({failedConnects, tokenRejected, tokenChecked: true, delayMs: reconnectDelayMs,
                                     maxDelayMs: RECONNECT_MAX_MS}));
        refresh();
      });
    return;
  }
  scheduleAfter(plan);
}

function scheduleAfter(plan) {
  if (reconnectTimer !== null) return;
  reconnectTimer = setTimeout(connect, plan.waitMs);
  reconnectDelayMs = plan.nextDelayMs;
}

function sendPing() { send({op: 'ping', clientTimeMs: wallNowMs()}); }

/// The page's estimate of the console's clock now, ms since the Unix epoch (null before the first pong).
function consoleNowMs() { return figures.clockOffsetMs === null ? null : wallNowMs() + figures.clockOffsetMs; }

function onPong(message) {
  const sentMs = message.clientTimeMs, serverMs = message.serverTimeNs / 1e6, nowMs = wallNowMs();
  if (!Number.isFinite(sentMs) || !Number.isFinite(serverMs) || sentMs > nowMs) return;
  clockSamples.push({rttMs: nowMs - sentMs, offsetMs: serverMs - (sentMs + nowMs) / 2});
  while (clockSamples.length > CLOCK_SAMPLES) clockSamples.shift();
  const best = clockSamples.reduce((a, b) => (b.rttMs < a.rttMs ? b : a));
  figures.clockOffsetMs = best.offsetMs;
  figures.clockRttMs = best.rttMs;
}

function onMessage(data) {
  if (data instanceof ArrayBuffer) { onFrame(data); return; }
  let message;
  try { message = JSON.parse(data); } catch { showMessage('the console sent a text frame that is not JSON', 'alarm'); return; }
  switch (message?.op) {
    case 'hello':
      figures.clientId = message.clientId;
      if (message.protocol !== PROTOCOL) showMessage(`the console speaks ${message.protocol}, this page ${PROTOCOL}`, 'alarm');
      $('console-name').textContent = `${message.console ?? 'vpsc-console'} · ${message.pair ?? ''}`;
      break;
    case 'control': setControl(message.holder, message.you === true); break;
    case 'pong': onPong(message); break;
    case 'status':
      figures.status = message;
      statusReceivedAtMs = performance.now();
      refresh();
      break;
    case 'refused':
      figures.lastRefused = message;
      showMessage(`refused ${message.what} (${message.kind}): ${message.why}`, 'warn');
      break;
    case 'resetSent': showMessage(`safety-gate reset sent by ${message.by}`, 'ok'); break;
    default: showMessage(`the console sent an unknown message '${String(message?.op)}'`, 'warn');
  }
}

// ---- control ----
function setControl(holder, you) {
  const was = figures.controlling;
  figures.controlling = you;
  figures.controlHolder = holder ?? null;
  if (was && !you) stopInput('control lost', {sendRelease: false});
  $('control-holder').textContent = you ? 'You have control'
    : holder ? `Control: ${holder.name} (${holder.remote})` : 'Nobody has control';
  if (!you) cancelReset();
  refresh();
}

// ---- the live view ----
const view = {decoding: false, pending: null, bitmap: null, shownAtMs: null, captureMs: null, ageAtShowMs: null};

function parseFrame(buffer) {
  if (buffer.byteLength < FRAME_HEADER_BYTES) return {error: `${buffer.byteLength} bytes, shorter than the header`};
  const d = new DataView(buffer);
  if (d.getUint32(0, true) !== FRAME_MAGIC) return {error: 'not a VPCF frame'};
  if (d.getUint32(4, true) !== 1) return {error: `frame version ${d.getUint32(4, true)}, expected 1`};
  const length = d.getUint32(40, true);
  if (FRAME_HEADER_BYTES + length !== buffer.byteLength)
    return {error: `JPEG length ${length} does not match the frame's ${buffer.byteLength - FRAME_HEADER_BYTES} bytes`};
  return {
    captureMs: Number(d.getBigInt64(8, true)) / 1e6,
    receiveMs: Number(d.getBigInt64(16, true)) / 1e6,
    sendMs: Number(d.getBigInt64(24, true)) / 1e6,
    width: d.getUint32(32, true), height: d.getUint32(36, true),
    jpeg: new Uint8Array(buffer, FRAME_HEADER_BYTES, length),
  };
}

function onFrame(buffer) {
  const frame = parseFrame(buffer);
  if (frame.error) {
    figures.framesRefused += 1;
    if (figures.framesRefused === 1) showMessage(`camera frame refused: ${frame.error}`, 'alarm');
    return;
  }
  if (view.decoding) {
    if (view.pending) figures.framesDropped += 1;  // newest wins
    view.pending = frame;
    return;
  }
  decode(frame);
}

function decode(frame) {
  view.decoding = true;
  createImageBitmap(new Blob([frame.jpeg], {type: 'image/jpeg'}))
    .then((bitmap) => {
      if (view.bitmap && typeof view.bitmap.close === 'function') view.bitmap.close();
      view.bitmap = bitmap;
      drawView();
      const now = consoleNowMs();
      const age = now === null ? null : now - frame.captureMs;
      view.shownAtMs = performance.now();
      view.captureMs = frame.captureMs;
      view.ageAtShowMs = age;
      figures.framesShown += 1;
      figures.lastFrameAgeMs = age;
      if (age !== null) {
        figures.frameAgesMs.push(age);
        if (figures.frameAgesMs.length > FRAME_AGES_KEPT) figures.frameAgesMs.shift();
      }
    })
    .catch((e) => {
      figures.framesRefused += 1;
      showMessage(`a camera frame did not decode: ${e.message}`, 'warn');
    })
    .finally(() => {
      view.decoding = false;
      if (view.pending) {
        const next = view.pending;
        view.pending = null;
        decode(next);
      }
    });
}

function drawView() {
  const canvas = $('view');
  const ratio = window.devicePixelRatio || 1;
  const width = Math.max(1, Math.round(canvas.clientWidth * ratio)), height = Math.max(1, Math.round(canvas.clientHeight * ratio));
  if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
  const context = canvas.getContext('2d');
  context.fillStyle = '#000';
  context.fillRect(0, 0, width, height);
  const image = view.bitmap;
  if (!image) return;
  const scale = Math.min(width / image.width, height / image.height);
  const w = image.width * scale, h = image.height * scale;
  context.drawImage(image, (width - w) / 2, (height - h) / 2, w, h);
}

/// The shown frame's age: at its display, or -- once frames stop coming -- its age now.
function frameAgeMs() {
  if (view.shownAtMs === null) return null;
  if (performance.now() - view.shownAtMs <= FRAME_STALE_MS) return view.ageAtShowMs;
  const now = consoleNowMs();
  return now === null ? view.ageAtShowMs : now - view.captureMs;
}

// ---- the overlay ----
const OVERLAY_PARTS = {mode: 'mode', visibility: 'visibility', gate: 'gate', solver: 'solver', inputLink: 'input-link',
                       eeError: 'ee-error', latency: 'latency', frameAge: 'frame-age'};
let lastOverlay = null;

function refresh() {
  const open = figures.socketState === 'open';
  const d = describeStatus(figures.status, performance.now(),
                           {statusReceivedAtMs, linkOpen: open, frameAgeMs: frameAgeMs(), tokenRejected});
  lastOverlay = d;
  for (const [part, id] of Object.entries(OVERLAY_PARTS)) {
    const element = $(id);
    if (element.textContent !== d[part].text) element.textContent = d[part].text;
    element.dataset.level = d[part].level;
  }
  const banner = $('banner');
  banner.textContent = d.banner.text;
  banner.hidden = d.banner.lines.length === 0;
  banner.dataset.level = d.banner.level ?? '';
  const body = document.body.classList;
  body.toggle('controlling', figures.controlling);
  body.toggle('tool-hidden', d.toolHidden);
  body.toggle('gate-latched', d.gateLatched);
  body.toggle('no-link', d.noLink);
  $('link-state').textContent = d.noLink ? d.linkText
    : `Link: OK${figures.clockRttMs !== null ? ` · ping ${figures.clockRttMs.toFixed(1)} ms` : ''}`;
  $('link-state').dataset.level = d.noLink ? 'alarm' : 'ok';
  const problems = $('problems');
  const texts = d.problems.map((p) => p.text).join('\n');
  if (problems.dataset.texts !== texts) {
    problems.dataset.texts = texts;
    problems.replaceChildren(...d.problems.map((p) => {
      const item = document.createElement('li');
      item.textContent = p.text;
      item.dataset.level = p.level;
      return item;
    }));
  }
  $('take-control').disabled = !open || figures.controlling;
  $('release-control').disabled = !open || !figures.controlling;
  $('reset-gate').disabled = !open || !figures.controlling;
  $('recentre').disabled = !xrSession;
  $('device').textContent = `Input: ${{keyboard: 'keyboard and mouse', gamepad: 'gamepad', vr: 'VR controllers', none: 'none'}[figures.device]}` +
    (figures.controlling ? (figures.inputActive ? ' · sending' : ' · idle (press a key or move a stick)') : ' · take control to drive');
}

// ---- the safety-gate reset: two steps, only while in control ----
let resetTimer = null;
function askReset() {
  if (!figures.controlling) return;
  $('reset-confirm-row').hidden = false;
  $('reset-gate').hidden = true;
  clearTimeout(resetTimer);
  resetTimer = setTimeout(cancelReset, RESET_CONFIRM_TIMEOUT_MS);
  $('cancel-reset').focus();
}
function confirmReset() {
  if (figures.controlling) send({op: 'resetSafetyGate', confirm: true});
  cancelReset();
}
function cancelReset() {
  clearTimeout(resetTimer);
  $('reset-confirm-row').hidden = true;
  $('reset-gate').hidden = false;
}

// ---- hand input ----
let hands = createHandsState();
let lastControllers = null;
let sequence = crypto.getRandomValues(new Uint32Array(1))[0];  // a reload is a new stream
figures.sequenceStart = sequence;
const keysDown = new Set();
let keysPressed = new Set();
const mouse = {dragging: false, pointerId: null, dx: 0, dy: 0};
let lastStepMs = performance.now();
let xrSession = null;

/// Sending is allowed: in control, the socket open, the page visible and focused (the XR path needs no focus).
function mayDrive() {
  return figures.controlling && socket !== null && socket.readyState === WebSocket.OPEN &&
         document.visibilityState === 'visible' && (xrSession !== null || document.hasFocus());
}

let pendingPressEdges = NO_PRESS_EDGES;  // press edges of skipped packets, for the next one sent

function sendControllers(controllers, {release = false} = {}) {
  lastControllers = controllers;
  if (!socket || socket.readyState !== WebSocket.OPEN) return;
  if (socket.bufferedAmount > MAX_BUFFERED_BYTES) {
    figures.packetsSkipped += 1;
    if (!release) pendingPressEdges = keepPressEdges(pendingPressEdges, controllers);
    return;
  }
  // A release packet releases everything: an exploration press still pending is dropped with the input.
  const sent = release ? controllers : withPressEdges(controllers, pendingPressEdges);
  pendingPressEdges = NO_PRESS_EDGES;
  sequence = (sequence + 1) >>> 0;
  // The page's clock, monotonic over its life (performance.timeOrigin + performance.now(), never Date.now()):
  // the console judges each packet's delay on it (late).
  const ms = wallNowMs();
  const senderTimeNs = BigInt(Math.floor(ms)) * 1000000n + BigInt(Math.round((ms % 1) * 1e6));
  socket.send(encodeOperatorPacket({sequence, senderTimeNs, controllers: sent}));
  figures.packetsSent += 1;
}

/// Input stopped: one packet with every button released (the current pose), then nothing until a device
/// gives input again.
function stopInput(why, {sendRelease = true} = {}) {
  keysDown.clear();
  keysPressed = new Set();
  mouse.dragging = false;
  mouse.dx = mouse.dy = 0;
  pendingPressEdges = NO_PRESS_EDGES;
  if (!figures.inputActive) return;
  figures.inputActive = false;
  if (sendRelease && lastControllers && figures.controlling) {
    if (figures.device === 'vr') sendControllers(lastControllers.map((c) => ({...c, buttons: 0})), {release: true});
    else { const r = releaseHands(hands); hands = r.state; sendControllers(r.controllers, {release: true}); }
  } else if (figures.device !== 'vr') {
    hands = releaseHands(hands).state;
  }
  showMessage(`input stopped: ${why}; buttons released`, 'ok');
  refresh();
}

function standardGamepad() {
  const pads = typeof navigator.getGamepads === 'function' ? Array.from(navigator.getGamepads() ?? []) : [];
  return pads.find((p) => p && p.connected !== false && p.mapping === 'standard') ?? null;
}

function inputTick() {
  const now = performance.now();
  const dt = (now - lastStepMs) / 1000;
  lastStepMs = now;
  if (xrSession) return;  // the XR frame loop sends
  const pad = standardGamepad();
  if (figures.device === 'gamepad' && !pad && figures.inputActive) stopInput('the gamepad was disconnected');
  if (!mayDrive()) {
    keysPressed = new Set();
    mouse.dx = mouse.dy = 0;
    return;
  }
  const keyboardActive = keysDown.size > 0 || keysPressed.size > 0 || mouse.dx !== 0 || mouse.dy !== 0;
  const padResult = pad ? stepGamepadHands(hands, pad, dt) : null;
  if (keyboardActive) figures.device = 'keyboard';
  else if (padResult?.active) figures.device = 'gamepad';
  if (keyboardActive || padResult?.active) figures.inputActive = true;
  let result;
  if (figures.device === 'gamepad' && padResult) result = padResult;
  else result = stepKeyboardHands(hands, keysDown, {dx: mouse.dx, dy: mouse.dy}, dt, keysPressed);
  keysPressed = new Set();
  mouse.dx = mouse.dy = 0;
  hands = result.state;
  if (figures.inputActive) sendControllers(result.controllers);
}

function typingInAField(event) {
  const t = event.target;
  return t instanceof HTMLElement && (t.tagName === 'INPUT' || t.tagName === 'TEXTAREA' || t.isContentEditable);
}

function onKeyDown(event) {
  if (typingInAField(event) || !HAND_KEYS.has(event.code)) return;
  if (!figures.controlling) return;
  event.preventDefault();  // Space, the arrows and PageUp/PageDown must not scroll the page
  if (!event.repeat && !keysDown.has(event.code)) keysPressed.add(event.code);
  keysDown.add(event.code);
}
function onKeyUp(event) {
  if (!HAND_KEYS.has(event.code)) return;
  keysDown.delete(event.code);
  if (figures.controlling && !typingInAField(event)) event.preventDefault();
}

function setUpPointer() {
  const canvas = $('view');
  canvas.addEventListener('pointerdown', (event) => {
    if (event.button !== 0 || !figures.controlling) return;
    mouse.dragging = true;
    mouse.pointerId = event.pointerId;
    canvas.setPointerCapture?.(event.pointerId);
    event.preventDefault();
  });
  canvas.addEventListener('pointermove', (event) => {
    if (!mouse.dragging || event.pointerId !== mouse.pointerId) return;
    mouse.dx += event.movementX ?? 0;
    mouse.dy += event.movementY ?? 0;
  });
  const end = (event) => {
    if (event.pointerId !== mouse.pointerId) return;
    mouse.dragging = false;
    mouse.pointerId = null;
  };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('contextmenu', (event) => event.preventDefault());
}

// ---- WebXR ----
async function setUpXr() {
  const button = $('enter-vr');
  button.hidden = !(await xrSupported(navigator.xr));
  button.addEventListener('click', enterVr);
  $('recentre').addEventListener('click', () => xrSession?.recentre());
}

async function enterVr() {
  if (xrSession) { await xrSession.end(); return; }
  if (figures.inputActive) stopInput('switching to VR');
  const session = new XrOperatorSession({
    xr: navigator.xr,
    XRWebGLLayer: window.XRWebGLLayer,
    makeCanvas: () => document.createElement('canvas'),
    getImage: () => view.bitmap,
    getAlarm: () => !!(lastOverlay && (lastOverlay.toolHidden || lastOverlay.gateLatched)),
    onControllers: (controllers) => {
      lastControllers = controllers;
      if (!mayDrive() || !session.visible) return;
      figures.device = 'vr';
      figures.inputActive = true;
      sendControllers(controllers);
    },
    onVisibility: (visible) => { if (!visible) stopInput('the headset view is hidden'); },
    onEnd: () => {
      stopInput('the VR session ended');
      // The virtual hands go on from where the controllers were: no jump (the mapper would take one for a
      // tracking glitch) when the keyboard or a gamepad takes over.
      if (lastControllers) {
        const [right, left] = lastControllers;
        hands = {...hands, right: {position: [...right.position], orientation: [...right.orientation]},
                 left: {position: [...left.position], orientation: [...left.orientation]}, nudgeOffset: [0, 0, 0], look: [0, 0]};
      }
      xrSession = null;
      figures.xrActive = false;
      $('enter-vr').textContent = 'Enter VR';
      refresh();
    },
    log: (text) => showMessage(text, 'warn'),
  });
  try {
    xrSession = session;
    figures.xrActive = true;
    $('enter-vr').textContent = 'Exit VR';
    await session.start();
  } catch (e) {
    xrSession = null;
    figures.xrActive = false;
    $('enter-vr').textContent = 'Enter VR';
    showMessage(`VR could not start: ${e.message}`, 'alarm');
  }
  refresh();
}

// ---- start ----
function start() {
  stripTokenFromAddress();
  const nameField = $('operator-name');
  nameField.maxLength = MAX_NAME_CHARS;
  nameField.value = cleanName(window.localStorage?.getItem(NAME_STORAGE_KEY) ?? '');
  nameField.addEventListener('change', () => {
    const name = operatorName();
    nameField.value = name;
    window.localStorage?.setItem(NAME_STORAGE_KEY, name);
    if (name) send({op: 'hello', name});
  });
  nameField.addEventListener('keydown', (event) => { if (event.key === 'Enter') nameField.blur(); });
  $('take-control').addEventListener('click', () => send({op: 'takeControl'}));
  $('release-control').addEventListener('click', () => {
    stopInput('control released');
    send({op: 'releaseControl'});
  });
  $('reset-gate').addEventListener('click', askReset);
  $('confirm-reset').addEventListener('click', confirmReset);
  $('cancel-reset').addEventListener('click', cancelReset);
  window.addEventListener('keydown', onKeyDown);
  window.addEventListener('keyup', onKeyUp);
  window.addEventListener('blur', () => { if (!xrSession) stopInput('the window lost focus'); });
  document.addEventListener('visibilitychange', () => {
    if (document.visibilityState !== 'visible') stopInput('the page is hidden');
  });
  window.addEventListener('pagehide', () => stopInput('the page is closing'));
  window.addEventListener('gamepadconnected', (event) => showMessage(`gamepad connected: ${event.gamepad.id}`, 'ok'));
  window.addEventListener('gamepaddisconnected', (event) => {
    showMessage(`gamepad disconnected: ${event.gamepad.id}`, 'warn');
    if (figures.device === 'gamepad' && !standardGamepad()) stopInput('the gamepad was disconnected');
  });
  window.addEventListener('resize', drawView);
  setUpPointer();
  setUpXr().catch((e) => showMessage(`WebXR: ${e.message}`, 'warn'));
  setInterval(inputTick, INPUT_PERIOD_MS);
  setInterval(refresh, OVERLAY_PERIOD_MS);
  drawView();
  refresh();
  connect();
}

start();
