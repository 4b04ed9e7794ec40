// The operator-input packet, version 1 (solver/formats/operator_packet.hpp,
// docs/components/input-bridge.md#the-operator-input-packet-version-1): 156 bytes, every field
// little-endian, CRC-32 (IEEE, as zlib's crc32) of bytes 0..151 at 152. The page sends one such packet
// per WebSocket binary message; vpsc-console judges it with the same decoder as vpsc-input-bridge.
// Pure: no DOM, importable from Node.

export const PACKET_SIZE = 156;
export const PACKET_VERSION = 1;
/// Button bits of version 1: controller 0 (right hand, manipulator) uses the clutch, controller 1 (left
/// hand, camera) the nudge and the exploration toggle (the mapper toggles on each press edge).
export const BUTTON_CLUTCH = 1 << 0;
export const BUTTON_NUDGE = 1 << 1;
export const BUTTON_EXPLORATION = 1 << 2;
export const DEFINED_BUTTONS = BUTTON_CLUTCH | BUTTON_NUDGE | BUTTON_EXPLORATION;

const MAGIC = [0x56, 0x50, 0x49, 0x4e];  // "VPIN"
const CONTROLLER_OFFSET = 24;
const CONTROLLER_SIZE = 64;
const CRC_OFFSET = 152;
const UINT64_LIMIT = 1n << 64n;

const CRC_TABLE = (() => {
  const table = new Uint32Array(256);
  for (let n = 0; n < 256; ++n) {
    let c = n;
    for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    table[n] = c >>> 0;
  }
  return table;
})();

/// CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of `bytes` (a Uint8Array), as an unsigned 32-bit number.
export function crc32(bytes) {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; ++i) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

function checkFiniteArray(value, length, what) {
  if (!Array.isArray(value) || value.length !== length)
    throw new TypeError(`${what}: expected an array of ${length} numbers, got ${JSON.stringify(value)}`);
  value.forEach((v, i) => {
    if (typeof v !== 'number' || !Number.isFinite(v))
      throw new RangeError(`${what}[${i}]: expected a finite number, got ${v} ` +
                           '(a pose that is not finite goes out as tracking valid 0 with the last good pose)');
  });
}

/// Encodes one operator sample:
///   {sequence: integer in [0, 2^32), senderTimeNs: BigInt ns since the Unix epoch in [0, 2^64),
///    controllers: [right, left], each {trackingValid: boolean, buttons: integer of DEFINED_BUTTONS bits,
///    position: [x, y, z] (m, tracking frame), orientation: [x, y, z, w] (unit quaternion, tracking frame)}}
/// -> a 156-byte ArrayBuffer. Throws TypeError/RangeError naming the field for anything else (a NaN pose
/// included: the packet never carries one).
export function encodeOperatorPacket(sample) {
  const {sequence, senderTimeNs, controllers} = sample ?? {};
  if (!Number.isInteger(sequence) || sequence < 0 || sequence > 0xffffffff)
    throw new RangeError(`sequence: expected an integer in [0, 4294967295], got ${sequence}`);
  if (typeof senderTimeNs !== 'bigint' || senderTimeNs < 0n || senderTimeNs >= UINT64_LIMIT)
    throw new RangeError(`senderTimeNs: expected a BigInt in [0, 2^64), got ${String(senderTimeNs)}`);
  if (!Array.isArray(controllers) || controllers.length !== 2)
    throw new TypeError('controllers: expected [right hand, left hand] (2 controllers)');
  const buffer = new ArrayBuffer(PACKET_SIZE);
  const view = new DataView(buffer);
  MAGIC.forEach((b, i) => view.setUint8(i, b));
  view.setUint16(4, PACKET_VERSION, true);
  view.setUint16(6, 0, true);
  view.setUint32(8, sequence, true);
  view.setBigUint64(12, senderTimeNs, true);
  view.setUint8(20, 2);
  controllers.forEach((c, index) => {
    const what = `controllers[${index}]`;
    if (typeof c?.trackingValid !== 'boolean')
      throw new TypeError(`${what}.trackingValid: expected a boolean, got ${c?.trackingValid}`);
    if (!Number.isInteger(c.buttons) || c.buttons < 0 || (c.buttons & ~DEFINED_BUTTONS) !== 0)
      throw new RangeError(`${what}.buttons: expected an integer of bits 0-2 (clutch, nudge, exploration), ` +
                           `got ${c.buttons}`);
    checkFiniteArray(c.position, 3, `${what}.position`);
    checkFiniteArray(c.orientation, 4, `${what}.orientation`);
    const base = CONTROLLER_OFFSET + CONTROLLER_SIZE * index;
    view.setUint8(base, c.trackingValid ? 1 : 0);
    view.setUint32(base + 4, c.buttons, true);
    c.position.forEach((v, i) => view.setFloat64(base + 8 + 8 * i, v, true));
    c.orientation.forEach((v, i) => view.setFloat64(base + 32 + 8 * i, v, true));
  });
  view.setUint32(CRC_OFFSET, crc32(new Uint8Array(buffer, 0, CRC_OFFSET)), true);
  return buffer;
}

/// Decodes a packet (an ArrayBuffer or a typed array of exactly 156 bytes) with the receiver's rules
/// (magic, version, CRC, reserved fields) -> the sample as encodeOperatorPacket takes it. Throws an Error
/// whose `kind` is the bridge's name for what is wrong (truncated, oversized, magic, version, crc, field).
/// For tests and tools: the page itself only encodes.
export function decodeOperatorPacket(data) {
  const bytes = data instanceof ArrayBuffer ? new Uint8Array(data)
                                            : new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  const fail = (kind, why) => Object.assign(new Error(`operator packet: ${why}`), {kind});
  if (bytes.length < PACKET_SIZE) throw fail('truncated', `${bytes.length} bytes, expected ${PACKET_SIZE}`);
  if (bytes.length > PACKET_SIZE) throw fail('oversized', `${bytes.length} bytes, expected ${PACKET_SIZE}`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, PACKET_SIZE);
  if (!MAGIC.every((b, i) => bytes[i] === b)) throw fail('magic', 'not a vpsc operator-input packet');
  const version = view.getUint16(4, true);
  if (version !== PACKET_VERSION) throw fail('version', `version ${version}, expected ${PACKET_VERSION}`);
  if (view.getUint32(CRC_OFFSET, true) !== crc32(bytes.subarray(0, CRC_OFFSET))) throw fail('crc', 'bad CRC');
  const field = (offset, name, value, valid) => fail('field', `${name} at offset ${offset} is ${value}; ${valid}`);
  if (view.getUint16(6, true) !== 0) throw field(6, 'flags', view.getUint16(6, true), 'must be 0');
  if (bytes[20] !== 2) throw field(20, 'controller count', bytes[20], 'must be 2');
  for (let i = 21; i < 24; ++i) if (bytes[i] !== 0) throw field(i, 'reserved', bytes[i], 'must be 0');
  const controllers = [0, 1].map((index) => {
    const base = CONTROLLER_OFFSET + CONTROLLER_SIZE * index;
    if (bytes[base] > 1) throw field(base, 'tracking valid', bytes[base], 'must be 0 or 1');
    for (let i = 1; i < 4; ++i) if (bytes[base + i] !== 0) throw field(base + i, 'reserved', bytes[base + i], 'must be 0');
    const buttons = view.getUint32(base + 4, true);
    if ((buttons & ~DEFINED_BUTTONS) !== 0) throw field(base + 4, 'buttons', buttons, 'bits 3-31 must be 0');
    return {
      trackingValid: bytes[base] === 1,
      buttons,
      position: [0, 1, 2].map((i) => view.getFloat64(base + 8 + 8 * i, true)),
      orientation: [0, 1, 2, 3].map((i) => view.getFloat64(base + 32 + 8 * i, true)),
    };
  });
  return {sequence: view.getUint32(8, true), senderTimeNs: view.getBigUint64(12, true), controllers};
}
