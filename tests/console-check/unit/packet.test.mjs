// The page's operator-input packet against the project's C++ encoder: data/operator_packet_*.bin were
// written by vpsc::input::encodePacket (data/make_golden_packets.cpp, see its header) from the samples below.
import test from 'node:test';
import assert from 'node:assert/strict';
import {readFileSync} from 'node:fs';
import zlib from 'node:zlib';
import {
  PACKET_SIZE, BUTTON_CLUTCH, BUTTON_NUDGE, BUTTON_EXPLORATION, crc32, encodeOperatorPacket, decodeOperatorPacket,
} from '../../../components/vpsc-console/web/packet.js';

const golden = (name) => new Uint8Array(readFileSync(new URL(`data/${name}`, import.meta.url)));

const engagedSample = {
  sequence: 0xdeadbeef,
  senderTimeNs: 1766400000123456789n,
  controllers: [
    {trackingValid: true, buttons: BUTTON_CLUTCH, position: [0.125, -1.5, 0.3],
     orientation: [0.1, -0.2, 0.3, 0.9273618495495703]},
    {trackingValid: true, buttons: BUTTON_NUDGE | BUTTON_EXPLORATION, position: [-0.2, 1.1, 0.45],
     orientation: [0.0, 0.7071067811865476, 0.0, 0.7071067811865476]},
  ],
};
const releasedSample = {
  sequence: 7,
  senderTimeNs: 42n,
  controllers: [
    {trackingValid: false, buttons: 0, position: [0, 0, 0], orientation: [0, 0, 0, 1]},
    {trackingValid: true, buttons: 0, position: [0, 0, 0], orientation: [0, 0, 0, 1]},
  ],
};

test('packet: the bytes equal the C++ encoder\'s for an engaged sample (clutch, nudge, exploration)', () => {
  const bytes = new Uint8Array(encodeOperatorPacket(engagedSample));
  assert.equal(bytes.length, PACKET_SIZE);
  assert.deepEqual(bytes, golden('operator_packet_engaged.bin'));
});

test('packet: the bytes equal the C++ encoder\'s for a released, partly untracked sample', () => {
  assert.deepEqual(new Uint8Array(encodeOperatorPacket(releasedSample)), golden('operator_packet_released.bin'));
});

test('packet: crc32 is zlib\'s (reference values, and node:zlib where it has crc32)', () => {
  assert.equal(crc32(new TextEncoder().encode('123456789')), 0xcbf43926);  // the CRC-32/ISO-HDLC check value
  assert.equal(crc32(new Uint8Array(0)), 0);
  assert.equal(crc32(new TextEncoder().encode('The quick brown fox jumps over the lazy dog')), 0x414fa339);
  if (typeof zlib.crc32 === 'function') {
    let seed = 12345;
    for (let n = 0; n < 50; ++n) {
      const bytes = new Uint8Array(n * 7 + 1);
      for (let i = 0; i < bytes.length; ++i) bytes[i] = (seed = (seed * 1103515245 + 12345) >>> 0) >>> 24;
      assert.equal(crc32(bytes), zlib.crc32(bytes));
    }
  }
});

test('packet: decode gives back what was encoded, and the golden packets decode', () => {
  const decoded = decodeOperatorPacket(encodeOperatorPacket(engagedSample));
  assert.deepEqual(decoded, engagedSample);
  assert.deepEqual(decodeOperatorPacket(golden('operator_packet_released.bin')), releasedSample);
});

test('packet: decode refuses damage by the bridge\'s kinds', () => {
  const good = golden('operator_packet_engaged.bin');
  const kindOf = (bytes) => { try { decodeOperatorPacket(bytes); return 'none'; } catch (e) { return e.kind; } };
  assert.equal(kindOf(good.subarray(0, 155)), 'truncated');
  assert.equal(kindOf(new Uint8Array(157)), 'oversized');
  const damaged = (offset, value) => { const b = good.slice(); b[offset] = value; return b; };
  assert.equal(kindOf(damaged(0, 0x41)), 'magic');
  assert.equal(kindOf(damaged(4, 2)), 'version');
  assert.equal(kindOf(damaged(100, good[100] ^ 1)), 'crc');
  const withCrc = (b) => { new DataView(b.buffer).setUint32(152, crc32(b.subarray(0, 152)), true); return b; };
  assert.equal(kindOf(withCrc(damaged(6, 1))), 'field');
  assert.equal(kindOf(withCrc(damaged(20, 3))), 'field');
  assert.equal(kindOf(withCrc(damaged(24, 2))), 'field');
  assert.equal(kindOf(withCrc(damaged(28, 8))), 'field');
});

test('packet: encode refuses what the packet cannot carry, naming the field', () => {
  const withRight = (change) => ({...engagedSample, controllers: [{...engagedSample.controllers[0], ...change},
                                                                  engagedSample.controllers[1]]});
  assert.throws(() => encodeOperatorPacket({...engagedSample, sequence: -1}), /sequence/);
  assert.throws(() => encodeOperatorPacket({...engagedSample, sequence: 2 ** 32}), /sequence/);
  assert.throws(() => encodeOperatorPacket({...engagedSample, sequence: 1.5}), /sequence/);
  assert.throws(() => encodeOperatorPacket({...engagedSample, senderTimeNs: 5}), /senderTimeNs/);
  assert.throws(() => encodeOperatorPacket({...engagedSample, senderTimeNs: 1n << 64n}), /senderTimeNs/);
  assert.throws(() => encodeOperatorPacket({...engagedSample, controllers: [engagedSample.controllers[0]]}),
                /controllers/);
  assert.throws(() => encodeOperatorPacket(withRight({buttons: 8})), /controllers\[0\]\.buttons/);
  assert.throws(() => encodeOperatorPacket(withRight({trackingValid: 1})), /controllers\[0\]\.trackingValid/);
  assert.throws(() => encodeOperatorPacket(withRight({position: [0, NaN, 0]})), /controllers\[0\]\.position\[1\]/);
  assert.throws(() => encodeOperatorPacket(withRight({orientation: [0, 0, 1]})), /controllers\[0\]\.orientation/);
  assert.throws(() => encodeOperatorPacket(withRight({orientation: [0, 0, 0, Infinity]})), /orientation\[3\]/);
});
