#!/usr/bin/env python3
"""spacenavd going wrong in the middle of an event. A daemon that has the clutch (button 0) pressed and the
cap pushed, then writes half an event (16 of 32 bytes) and either closes the socket (MODE close) or sends
nothing more (MODE stall), must count as lost: every button released, the hand still
(docs/components/input-device.md "spacenavd gone"). Before the fix the backend peeked 16 < 32 bytes and
returned without ever seeing the end of file behind them: the clutch stayed engaged, the hand kept moving.
    spacemouse_partial_event.py BUILD_DIR PORT MODE    exit 0 when the clutch is released, 1 when not."""
import os, socket, struct, subprocess, sys, tempfile, threading, time

build, port, mode = sys.argv[1], int(sys.argv[2]), sys.argv[3]
if mode not in ("close", "stall"):
    sys.exit("MODE: close or stall, not '%s'" % mode)
tmp = tempfile.mkdtemp()
path = os.path.join(tmp, "spnav.sock")
ls = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
ls.bind(path)
ls.listen(5)
udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
udp.bind(("127.0.0.1", port))
udp.settimeout(0.2)
packets = []  # (arrival, clutch, x)


def receive():
    while True:
        try:
            d = udp.recv(512)
        except socket.timeout:
            continue
        except OSError:
            return
        (b,) = struct.unpack_from("<I", d, 28)
        (x,) = struct.unpack_from("<d", d, 32)
        packets.append((time.monotonic(), b & 1, x))


threading.Thread(target=receive, daemon=True).start()
dev = subprocess.Popen([os.path.join(build, "components", "vpsc-input-device"), "--device", "spacemouse",
                        "--to", "127.0.0.1:%d" % port], env=dict(os.environ, SPNAV_SOCKET=path),
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
ev = lambda *v: struct.pack("<8i", *(list(v) + [0] * (8 - len(v))))
try:
    while True:  # the backend's own probe connects and closes at once; libspnav's connection speaks
        c, _ = ls.accept()
        c.settimeout(2.0)
        first = c.recv(4)
        if first:
            break
        c.close()
    c.sendall(struct.pack("<I", 0x7faa0000 | 0x5500 | 1))  # protocol 1
    buf, t0 = b"", time.time()
    c.settimeout(0.2)
    while time.time() - t0 < 1.5:  # SET_NAME (no answer), SET_EVMASK (status 0), DEV_NAME ("Hostile")
        try:
            r = c.recv(32 - len(buf))
        except socket.timeout:
            continue
        buf += r
        if len(buf) < 32:
            continue
        rr, buf = list(struct.unpack("<8i", buf)), b""
        if rr[0] & 0xffff == 0x1000:
            continue
        if rr[0] & 0xffff == 0x2000:
            rr[1:7] = list(struct.unpack("<6i", b"Hostile".ljust(24, b"\0")))
            rr[7] = 8
        else:
            rr[7] = 0
        c.sendall(struct.pack("<8i", *rr))
    c.sendall(ev(1, 0))                           # button 0 pressed: the clutch
    c.sendall(ev(0, 200, 0, 0, 0, 0, 0, 8))      # cap pushed right
    time.sleep(0.5)
    engaged_before = bool(packets) and packets[-1][1] == 1
    c.sendall(ev(2, 0)[:16])                      # half a release event ...
    if mode == "close":
        c.close()                                 # ... and the daemon is gone
        ls.close()
    closed_at = time.monotonic()
    time.sleep(2.0)
    late = [p for p in packets if p[0] > closed_at + 0.5]
finally:
    dev.terminate()
    dev.wait(10)
if not engaged_before:
    print("FAILED: setup: the clutch was not engaged before the daemon went away")
    sys.exit(1)
if not late or any(p[1] for p in late):
    moved = late[-1][2] - late[0][2] if late else 0.0
    print("FAILED: 0.5-2 s after spacenavd %s mid-event: %d of %d packets still carry the clutch, the hand "
          "moved %.3f m in them" % ("closed" if mode == "close" else "stalled", sum(p[1] for p in late), len(late), moved))
    sys.exit(1)
moved = [q for q in late if q[2] != late[0][2]]
if moved:
    print("FAILED: the hand moved %.3f m after the loss" % (late[-1][2] - late[0][2]))
    sys.exit(1)
print("spacemouse: the clutch was released and the hand stopped after spacenavd %s mid-event (%d packets)" %
      ("closed" if mode == "close" else "stalled", len(late)))
