// A WebSocket client of vpsc-console (protocol vpsc.console.v1) for tests/integration/vpsc_console_input.sh:
// client A sends a packet before it has control (refused: not_controller), takes control, sends COUNT
// packets at 60 Hz (the page's encoder, components/vpsc-console/web/packet.js); client B is told who holds
// control when it asks for it and has its packet refused. Prints one line per finding; exits 1 on a
// protocol violation or a timeout.
//   node vpsc_console_input.mjs --url https://127.0.0.1:PORT/?token=T --ca CA.pem --ws-module DIR [--count N]
// DIR: a node_modules folder holding the npm package ws (tests/foxglove-check's).
import {readFileSync} from 'node:fs';
import {createRequire} from 'node:module';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(name);
  if (i < 0 || i + 1 >= args.length) {
    if (fallback !== undefined) return fallback;
    throw new Error(`${name} is required`);
  }
  return args[i + 1];
};
const pageUrl = new URL(option('--url'));
const ca = readFileSync(option('--ca'));
const count = Number(option('--count', '20'));
const WebSocket = createRequire(path.join(option('--ws-module'), 'x.js'))('ws');
const {encodeOperatorPacket, BUTTON_CLUTCH} = await import(
    path.join(here, '../../components/vpsc-console/web/packet.js'));

const token = pageUrl.searchParams.get('token');
const wsUrl = `wss://${pageUrl.host}/ws?token=${token}`;
const origin = `https://${pageUrl.host}`;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const fail = (why) => {
  console.log(`console-input: FAILED: ${why}`);
  process.exit(1);
};
setTimeout(() => fail('timed out after 60 s'), 60000).unref();

/// A client: its messages in order; next(op, pred) waits for the next one of that op.
function connect(name) {
  return new Promise((resolve, reject) => {
    const socket = new WebSocket(wsUrl, 'vpsc.console.v1', {ca, headers: {Origin: origin}});
    const client = {socket, messages: [], waiters: [], binary: 0};
    socket.on('message', (data, isBinary) => {
      if (isBinary) {
        client.binary++;
        return;
      }
      const m = JSON.parse(data.toString());
      client.messages.push(m);
      client.waiters = client.waiters.filter((w) => !w(m));
    });
    socket.on('open', () => {
      if (socket.protocol !== 'vpsc.console.v1') reject(new Error(`subprotocol '${socket.protocol}'`));
      socket.send(JSON.stringify({op: 'hello', name}));
      resolve(client);
    });
    socket.on('error', reject);
    client.next = (op, pred = () => true, after = 0) =>
      new Promise((res) => {
        const seen = client.messages.slice(after).find((m) => m.op === op && pred(m));
        if (seen) return res(seen);
        client.waiters.push((m) => (m.op === op && pred(m) ? (res(m), true) : false));
      });
  });
}

const pose = (i) => ({
  trackingValid: true,
  buttons: BUTTON_CLUTCH,
  position: [0.1 + 0.001 * i, 1.2, -0.3],
  orientation: [0, 0, 0, 1],
});
const packet = (sequence, i) =>
  Buffer.from(encodeOperatorPacket({
    sequence,
    senderTimeNs: BigInt(Date.now()) * 1000000n,
    controllers: [pose(i), {trackingValid: true, buttons: 0, position: [-0.2, 1.1, -0.3], orientation: [0, 0, 0, 1]}],
  }));

const a = await connect('alice');
const hello = await a.next('hello');
console.log(`console-input: hello protocol ${hello.protocol}, clientId ${hello.clientId}, pair ${hello.pair}`);
await a.next('control');

// Before taking control: refused, nothing published.
a.socket.send(packet(1000, 0));
const r0 = await a.next('refused');
console.log(`console-input: packet without control refused: kind ${r0.kind}`);

a.socket.send(JSON.stringify({op: 'takeControl'}));
await a.next('control', (m) => m.you === true);
console.log('console-input: alice holds control');
for (let i = 1; i <= count; ++i) {
  a.socket.send(packet(i, i));
  await sleep(1000 / 60);
}

const b = await connect('bob');
await b.next('control');
const before = b.messages.length;
b.socket.send(JSON.stringify({op: 'takeControl'}));
const rb = await b.next('refused', () => true, before);
console.log(`console-input: bob's takeControl refused: kind ${rb.kind}: ${rb.why}`);
b.socket.send(packet(5000, 0));
const rp = await b.next('refused', (m) => m.what === 'packet', before);
console.log(`console-input: bob's packet refused: kind ${rp.kind}`);

// The status carries the console's counts.
const status = await a.next('status', (m) => m.console && m.console.accepted >= count);
console.log(`console-input: status: accepted ${status.console.accepted}, controller ${status.console.controller}, ` +
            `refused ${JSON.stringify(status.console.refused)}`);
const refusedAfterControl = a.messages.filter((m) => m.op === 'refused').length - 1;
console.log(`console-input: refusals of alice's ${count} packets: ${refusedAfterControl}`);
a.socket.close(1000, 'done');
b.socket.close(1000, 'done');
await sleep(200);
console.log('console-input: OK');
process.exit(0);
