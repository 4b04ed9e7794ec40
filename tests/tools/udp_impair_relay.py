#!/usr/bin/env python3
"""A UDP relay that delays and drops datagrams: link impairment without the kernel's netem.

launch-scripts/bench-two-hosts.sh puts it in a third network namespace between the two "hosts", each of
which advertises a relay address as its own (Cyclone's ExternalNetworkAddress), so every DDS datagram in
either direction passes through here:

  udp_impair_relay.py --ports FIRST-LAST --delay-ms D --loss PERCENT --seed S \\
      --forward LISTEN_IP=TARGET_IP [--forward LISTEN_IP=TARGET_IP ...]

Each datagram arriving at LISTEN_IP:port (port in FIRST..LAST) is dropped with probability PERCENT/100, else
sent to TARGET_IP:port D ms after it arrived (order kept, like a fixed-delay link). Runs until SIGTERM; prints
its counts on exit.
"""
import argparse
import heapq
import random
import selectors
import signal
import socket
import sys
import time

p = argparse.ArgumentParser()
p.add_argument("--ports", required=True)
p.add_argument("--delay-ms", type=float, default=0.0)
p.add_argument("--loss", type=float, default=0.0)
p.add_argument("--seed", type=int, default=1)
p.add_argument("--forward", action="append", required=True)
a = p.parse_args()
first, last = (int(x) for x in a.ports.split("-"))
rng = random.Random(a.seed)
sel = selectors.DefaultSelector()
out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
for f in a.forward:
    listen, target = f.split("=")
    for port in range(first, last + 1):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        s.bind((listen, port))
        s.setblocking(False)
        sel.register(s, selectors.EVENT_READ, (target, port))
queue, seq = [], 0
counts = {"in": 0, "dropped": 0, "out": 0}
running = True
def stop(*_):
    global running
    running = False
signal.signal(signal.SIGTERM, stop)
signal.signal(signal.SIGINT, stop)
delay = a.delay_ms / 1000.0
while running:
    now = time.monotonic()
    while queue and queue[0][0] <= now:
        _, _, data, dest = heapq.heappop(queue)
        try:
            out.sendto(data, dest)
            counts["out"] += 1
        except OSError:
            pass
    timeout = max(0.0, queue[0][0] - now) if queue else 0.2
    for key, _ in sel.select(timeout):
        while True:
            try:
                data = key.fileobj.recv(65536)
            except BlockingIOError:
                break
            counts["in"] += 1
            if rng.random() * 100.0 < a.loss:
                counts["dropped"] += 1
                continue
            seq += 1
            heapq.heappush(queue, (time.monotonic() + delay, seq, data, key.data))
print(f"udp_impair_relay: {counts['in']} in, {counts['dropped']} dropped, {counts['out']} out", file=sys.stderr)
