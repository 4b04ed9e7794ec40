#!/usr/bin/env python3
"""vpsc-input-device --device spacemouse driven through the real libspnav by tests/tools/fake_spacenavd.

The fake daemon listens on a private UNIX socket (SPNAV_SOCKET) and is driven step by step from here (its
script on stdin, one command at a time); the operator-input packets are received on a private UDP port and
decoded. Each step waits for what it caused (the daemon's log line, the packets), never for a fixed time, so
the test holds on a loaded machine; the only time limit is the patience for something that never comes.

  spacemouse_device.py BUILD_DIR PORT CASE    CASE: drive (clutch, direction and speed, dead zone, device and
                                              daemon loss) | limit (the speed limit) | no-device (a daemon
                                              without a device, one added later; a button above max_buttons) |
                                              huge (int32's extreme raw values clamped to full scale)
Prints "spacemouse: every check passed (CASE)" on success; exit 1 naming the failed check otherwise.
"""
import math
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

PATIENCE_S = 30.0  # for something that should come at once; only a failure waits this long
SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PACKET_SIZE = 156
CLUTCH = 1
FULL_SCALE = 350.0  # params/input-devices/spacemouse.yaml
DEAD_ZONE = 0.05
SPEED_M_S = 0.25

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED: " + what, flush=True)
    return ok


def require(ok, what):
    if not check(ok, what):
        raise SystemExit(finish(None))


class Packet:
    __slots__ = ("seq", "t_s", "buttons", "pos")

    def __init__(self, data):
        if len(data) != PACKET_SIZE or data[:4] != b"VPIN":
            raise ValueError("not an operator-input packet (%d bytes)" % len(data))
        self.seq, t_ns = struct.unpack_from("<IQ", data, 8)
        self.t_s = t_ns * 1e-9
        (self.buttons,) = struct.unpack_from("<I", data, 24 + 4)
        self.pos = struct.unpack_from("<3d", data, 24 + 8)

    @property
    def clutch(self):
        return bool(self.buttons & CLUTCH)


class Receiver:
    """Every packet sent to 127.0.0.1:PORT, in arrival order."""

    def __init__(self, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.sock.settimeout(0.2)
        self.packets, self.bad = [], []
        self.cond = threading.Condition()
        self.stop = False
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        while not self.stop:
            try:
                data = self.sock.recv(512)
            except socket.timeout:
                continue
            with self.cond:
                try:
                    self.packets.append(Packet(data))
                except ValueError as e:
                    self.bad.append(str(e))
                self.cond.notify_all()

    def count(self):
        with self.cond:
            return len(self.packets)

    def wait(self, what, predicate):
        """Waits until predicate(packets) is true; returns its value, or None after PATIENCE_S (a failure)."""
        deadline = time.monotonic() + PATIENCE_S
        with self.cond:
            while True:
                v = predicate(self.packets)
                if v:
                    return v
                left = deadline - time.monotonic()
                if left <= 0:
                    check(False, "waited %.0f s for %s" % (PATIENCE_S, what))
                    return None
                self.cond.wait(min(left, 0.5))

    def wait_more(self, n, what):
        """Waits for n packets more than there are now; returns the index of the first of them."""
        start = self.count()
        self.wait("%d packets (%s)" % (n, what), lambda p: len(p) >= start + n)
        return start


class FakeDaemon:
    def __init__(self, build, path, extra=()):
        self.proc = subprocess.Popen(
            [os.path.join(build, "tests", "fake_spacenavd"), "--socket", path, "--script", "-", *extra],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
        self.lines = []  # (wall-clock s, text)
        self.cond = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            t, _, text = line.rstrip("\n").partition(" ")
            with self.cond:
                try:
                    self.lines.append((int(t) * 1e-9, text))
                except ValueError:
                    self.lines.append((time.time(), line.rstrip("\n")))
                self.cond.notify_all()

    def wait(self, pattern, since=0):
        """The first log line at index >= since matching pattern: (index, time s, text), or None (a failure)."""
        rx = re.compile(pattern)
        deadline = time.monotonic() + PATIENCE_S
        with self.cond:
            while True:
                for i in range(since, len(self.lines)):
                    if rx.search(self.lines[i][1]):
                        return i, self.lines[i][0], self.lines[i][1]
                left = deadline - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    check(False, "fake_spacenavd never logged /%s/ (log: %s)" %
                          (pattern, [l[1] for l in self.lines[-8:]]))
                    return None
                self.cond.wait(min(left, 0.5))

    def send(self, command):
        """Runs one command now; returns the wall-clock time the daemon sent it (its log line)."""
        with self.cond:
            since = len(self.lines)
        self.proc.stdin.write("+0 " + command + "\n")
        self.proc.stdin.flush()
        name = command.split()[0]
        got = self.wait(r"^(sent %s|stopped listening|listening|client \d+ closed by)" % re.escape(name), since)
        require(got is not None, "the daemon ran '%s'" % command)
        return got[1]

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


class Device:
    def __init__(self, build, port, sock, params, tmp):
        self.log_path = os.path.join(tmp, "input-device.log")
        env = dict(os.environ, SPNAV_SOCKET=sock)
        self.log_file = open(self.log_path, "w")
        self.proc = subprocess.Popen(
            [os.path.join(build, "components", "vpsc-input-device"), "--device", "spacemouse", "--params", params,
             "--to", "127.0.0.1:%d" % port], env=env, stdout=self.log_file, stderr=subprocess.STDOUT)

    def log(self):
        with open(self.log_path) as f:
            return f.read()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                return self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        return self.proc.wait()


def moved(a, b):
    return any(x != y for x, y in zip(a.pos, b.pos))


def first_after(packets, start, predicate):
    for i in range(max(start, 1), len(packets)):
        if predicate(i):
            return i
    return None


def speed_check(p, i0, i1, expected_m_s, axis, what):
    """The right hand from packet i0-1 to i1 moved along `axis` only, at expected_m_s x the send times."""
    d = [p[i1].pos[k] - p[i0 - 1].pos[k] for k in range(3)]
    dt = p[i1].t_s - p[i0 - 1].t_s
    # Integrated over the ticks' own steady-clock intervals: within a tick or two of the send times.
    check(abs(d[axis] - expected_m_s * dt) <= 0.05 * abs(expected_m_s) * dt + 2 * abs(expected_m_s) / 90,
          "%s: moved %.5f m along %s in %.3f s, expected %.5f m/s (%.5f m)" %
          (what, d[axis], "xyz"[axis], dt, expected_m_s, expected_m_s * dt))
    for k in range(3):
        if k != axis:
            check(d[k] == 0.0, "%s: moved %.6f m along %s too" % (what, d[k], "xyz"[k]))


def clutch_and_motion_until(rx, daemon, i_from, what):
    """Waits for the first packet after i_from without the clutch; checks it also does not move (the loss is
    taken in one tick: no motion, no clutch) and that the packets before it were clutched and moving."""
    k = rx.wait(what, lambda p: first_after(p, i_from, lambda i: not p[i].clutch))
    if k is None:
        return None
    p = rx.packets
    check(p[k - 1].clutch, "%s: the packet before the release was clutched" % what)
    check(moved(p[k - 2], p[k - 1]), "%s: the hand was moving before the loss" % what)
    check(not moved(p[k - 1], p[k]), "%s: the packet that released the clutch still moved the hand" % what)
    return k


def case_drive(build, port, tmp):
    sock = os.path.join(tmp, "spnav.sock")
    params = os.path.join(SOURCE_DIR, "params", "input-devices", "spacemouse.yaml")
    rx = Receiver(port)
    daemon = FakeDaemon(build, sock)
    require(daemon.wait(r"^listening") is not None, "the fake daemon listens")
    dev = Device(build, port, sock, params, tmp)
    try:
        require(daemon.wait(r"request DEV_NAME$") is not None, "vpsc-input-device connected and asked the name")
        rx.wait_more(20, "after the connection")

        # 1. No clutch until button 0 is pressed (the cap pushed meanwhile moves the hand, unclutched).
        daemon.send("motion 175 0 0 0 0 0")
        rx.wait_more(30, "pushing without the clutch")
        t_press = daemon.send("press 0")
        k = rx.wait("the clutch after the press", lambda p: first_after(p, 0, lambda i: p[i].clutch))
        require(k is not None, "the clutch engaged after button 0 was pressed")
        p = rx.packets
        check(all(not q.clutch for q in p[:k]), "no clutch before the press")
        check(p[k].t_s >= t_press, "the first clutched packet was sent after the press (%.6f < %.6f)" %
              (p[k].t_s, t_press))

        # 2. Clutched, half deflection along spacenavd +x: the right hand's x grows at the configured speed
        # past the dead zone (0.5 -> (0.5 - 0.05) / 0.95 of 0.25 m/s), nothing else moves.
        i0 = rx.wait_more(90, "moving clutched") + 2  # a tick or two after the count: surely inside the motion
        p = rx.packets
        check(all(q.clutch for q in p[k:]), "the clutch stayed engaged while button 0 was held")
        expected = SPEED_M_S * (175 / FULL_SCALE - DEAD_ZONE) / (1 - DEAD_ZONE)
        speed_check(p, i0, len(p) - 1, expected, 0, "half deflection along +x")
        check(all(p[i].pos[0] > p[i - 1].pos[0] for i in range(i0, len(p))), "x grows at every packet")

        # 3. Inside the dead zone (0.029 and 0.034 of full scale < 0.05): nothing moves.
        daemon.send("motion 10 -10 12 0 0 0")
        # (The packets of the tick that read the event may still move: the stop is 10 packets without motion.)
        stop = rx.wait("the hand stopping in the dead zone",
                       lambda p: len(p) > 11 and all(not moved(p[j - 1], p[j]) for j in range(len(p) - 10, len(p)))
                       and len(p) - 11)
        if stop is not None:
            start = rx.wait_more(60, "inside the dead zone")
            p = rx.packets
            check(all(not moved(p[stop], q) for q in p[stop:]), "the hand moved inside the dead zone")
            check(all(q.clutch for q in p[start:]), "the clutch held inside the dead zone")

        # 4. The device removed while moving clutched: the clutch released in the packet that sees it, no motion.
        daemon.send("motion 350 0 0 0 0 0")
        rx.wait_more(20, "full deflection")
        i_before = rx.count()
        t_removed = daemon.send("remove-device")
        k = clutch_and_motion_until(rx, daemon, i_before, "device removed")
        if k is not None:
            rx.wait_more(40, "device removed")
            p = rx.packets
            check(all(not q.clutch and not moved(p[k], q) for q in p[k:]),
                  "no clutch and no motion while the device is away")
            check(all(q.clutch for q in p[i_before:k] if q.t_s < t_removed), "clutched until the removal")
        # Back, with button 0 still held on the device (spacenavd sends no event for it): no clutch.
        daemon.send("add-device")
        rx.wait_more(40, "device back, button still held")
        daemon.send("motion 350 0 0 0 0 0")
        i_back = rx.wait_more(30, "device back, pushed")
        p = rx.packets
        check(all(not q.clutch for q in p[i_back:]), "the clutch engaged after the device came back without a press")
        check(moved(p[i_back], p[-1]), "the hand moves again once the device is back")
        daemon.send("release 0")
        rx.wait_more(10, "released")
        t_press = daemon.send("press 0")
        k = rx.wait("the clutch after the fresh press",
                    lambda p: first_after(p, i_back, lambda i: p[i].clutch))
        if k is not None:
            check(rx.packets[k].t_s >= t_press, "the clutch engaged before the fresh press")

        # 5. The daemon killed (SIGKILL: its socket file stays, stale) while moving clutched.
        rx.wait_more(20, "moving clutched again")
        i_before = rx.count()
        daemon.kill()
        k = clutch_and_motion_until(rx, daemon, i_before, "daemon killed")
        rx.wait_more(120, "no daemon (reconnect attempts on a stale socket)")
        p = rx.packets
        if k is not None:
            check(all(not q.clutch and not moved(p[k], q) for q in p[k:]), "no clutch and no motion without a daemon")
        check("spacenavd closed the connection" in dev.log(), "the log says the daemon went away")
        check(dev.proc.poll() is None, "vpsc-input-device keeps running without a daemon")
        # The daemon back on the same path: vpsc-input-device reconnects by itself; the clutch needs a press.
        daemon = FakeDaemon(build, sock)
        require(daemon.wait(r"request DEV_NAME$") is not None, "vpsc-input-device reconnected to the new daemon")
        i_back = rx.wait_more(30, "reconnected")
        check(all(not q.clutch for q in rx.packets[i_back:]), "the clutch engaged after the reconnection by itself")
        t_press = daemon.send("press 0")
        daemon.send("motion 0 175 0 0 0 0")  # now up: the right hand's y grows
        k = rx.wait("the clutch after reconnecting", lambda p: first_after(p, i_back, lambda i: p[i].clutch))
        i0 = rx.wait_more(60, "moving up after the reconnection") + 2
        p = rx.packets
        if k is not None:
            check(p[k].t_s >= t_press, "the clutch engaged before the press after reconnecting")
        speed_check(p, i0, len(p) - 1, expected, 1, "half deflection along +y after reconnecting")
    finally:
        rc = dev.stop()
        daemon.stop()
        rx.stop = True
    check(rc == 0, "vpsc-input-device exit status %s (log:\n%s)" % (rc, dev.log()))
    log = dev.log()
    check(log.count("connected to spacenavd at " + sock) == 2, "two connections in the log:\n" + log)
    check("spacenavd: device removed" in log and "device back" in log, "the device loss and return in the log")
    check(not rx.bad, "undecodable packets: %s" % rx.bad[:3])
    seqs = [q.seq for q in rx.packets]
    check(all(b == a + 1 for a, b in zip(seqs, seqs[1:])), "sequence numbers +1 per packet")


def case_limit(build, port, tmp):
    """2 m/s per axis (the cap) at full deflection, limited to 0.5 m/s: the hand goes diagonally at the limit."""
    sock = os.path.join(tmp, "spnav.sock")
    with open(os.path.join(SOURCE_DIR, "params", "input-devices", "spacemouse.yaml")) as f:
        text = f.read()
    for a, b in (("translation_speed_m_s: [0.25, 0.25, 0.25]", "translation_speed_m_s: [2, 2, 2]"),
                 ("max_hand_speed_m_s: 1.0", "max_hand_speed_m_s: 0.5")):
        require(a in text, "the shipped spacemouse.yaml has '%s'" % a)
        text = text.replace(a, b)
    params = os.path.join(tmp, "fast.yaml")
    with open(params, "w") as f:
        f.write(text)
    rx = Receiver(port)
    daemon = FakeDaemon(build, sock)
    require(daemon.wait(r"^listening") is not None, "the fake daemon listens")
    dev = Device(build, port, sock, params, tmp)
    try:
        require(daemon.wait(r"request DEV_NAME$") is not None, "vpsc-input-device connected")
        rx.wait_more(10, "connected")
        i_push = rx.count()
        daemon.send("motion 350 350 350 0 0 0")  # right, up and forward (spacenavd +z: into the screen)
        first = rx.wait("the motion", lambda p: first_after(p, i_push, lambda i: moved(p[i - 1], p[i])))
        require(first is not None, "the hand moved")
        rx.wait_more(90, "at full deflection")
        p = rx.packets
        last = len(p) - 1
        travelled = 0.0
        for i in range(first + 1, last + 1):
            d = [p[i].pos[k] - p[i - 1].pos[k] for k in range(3)]
            n = math.sqrt(sum(v * v for v in d))
            travelled += n
            # A tick integrates at most max_step_s (0.1 s), at most at the limit.
            check(n <= 0.5 * 0.1 + 1e-12, "packet %d: a step of %.4f m, above 0.5 m/s x 0.1 s" % (i, n))
            check(d[0] > 0 and abs(d[0] - d[1]) < 1e-12 and abs(d[0] + d[2]) < 1e-12,
                  "packet %d: the step %s is not right, up and away in equal parts" % (i, d))
        dt = p[last].t_s - p[first].t_s
        check(abs(travelled - 0.5 * dt) <= 0.05 * 0.5 * dt + 2 * 0.5 / 90,
              "travelled %.4f m in %.3f s: not the 0.5 m/s limit (the gains alone: 5.2 m/s)" % (travelled, dt))
    finally:
        rc = dev.stop()
        daemon.stop()
        rx.stop = True
    check(rc == 0, "vpsc-input-device exit status %s" % rc)


def case_huge(build, port, tmp):
    """Raw values far past full scale (int32's extremes, which spacenavd's 8-int32 events can carry): clamped
    to a full deflection, so the hand goes at the configured full-deflection speed, in the pushed direction."""
    sock = os.path.join(tmp, "spnav.sock")
    params = os.path.join(SOURCE_DIR, "params", "input-devices", "spacemouse.yaml")
    rx = Receiver(port)
    daemon = FakeDaemon(build, sock)
    require(daemon.wait(r"^listening") is not None, "the fake daemon listens")
    dev = Device(build, port, sock, params, tmp)
    try:
        require(daemon.wait(r"request DEV_NAME$") is not None, "vpsc-input-device connected")
        daemon.send("press 0")
        k = rx.wait("the clutch after the press", lambda p: first_after(p, 0, lambda i: p[i].clutch))
        require(k is not None, "the clutch engaged after button 0 was pressed")
        daemon.send("motion 2147483647 0 0 0 0 0")
        i0 = rx.wait_more(90, "pushed to int32's maximum along +x") + 2
        speed_check(rx.packets, i0, len(rx.packets) - 1, SPEED_M_S, 0, "int32 maximum along +x")
        daemon.send("motion -2147483648 0 0 0 0 0")
        rx.wait_more(10, "the reversal")
        i1 = rx.wait_more(90, "pushed to int32's minimum along -x") + 2
        speed_check(rx.packets, i1, len(rx.packets) - 1, -SPEED_M_S, 0, "int32 minimum along -x")
    finally:
        rc = dev.stop()
        daemon.stop()
        rx.stop = True
    check(rc == 0, "vpsc-input-device exit status %s" % rc)


def case_no_device(build, port, tmp):
    """A daemon without a device: no clutch whatever the buttons; the device added: a press engages it; a
    button number above max_buttons is ignored and said once."""
    sock = os.path.join(tmp, "spnav.sock")
    params = os.path.join(SOURCE_DIR, "params", "input-devices", "spacemouse.yaml")
    rx = Receiver(port)
    daemon = FakeDaemon(build, sock, ["--no-device"])
    require(daemon.wait(r"^listening") is not None, "the fake daemon listens")
    dev = Device(build, port, sock, params, tmp)
    try:
        require(daemon.wait(r"request DEV_NAME: no device$") is not None, "vpsc-input-device asked for a device")
        daemon.send("press 0")
        daemon.send("motion 350 0 0 0 0 0")
        i0 = rx.wait_more(40, "no device")
        p = rx.packets
        check(all(not q.clutch and not moved(p[i0], q) for q in p[i0:]), "no clutch nor motion without a device")
        daemon.send("add-device")
        daemon.send("press 16")
        daemon.send("press 20")
        daemon.send("release 0")
        t_press = daemon.send("press 0")
        k = rx.wait("the clutch once the device is added", lambda p: first_after(p, i0, lambda i: p[i].clutch))
        if k is not None:
            check(rx.packets[k].t_s >= t_press, "clutched before the press")
        rx.wait_more(10, "clutched")
    finally:
        rc = dev.stop()
        daemon.stop()
        rx.stop = True
    log = dev.log()
    check(rc == 0, "vpsc-input-device exit status %s" % rc)
    check("no device yet" in log, "the log says the daemon has no device:\n" + log)
    check(log.count("button 16 ignored: max_buttons is 16") == 1 and "button 20" not in log,
          "a button above max_buttons said once:\n" + log)


def finish(case):
    if failures:
        print("spacemouse: %d check(s) FAILED" % len(failures), flush=True)
        return 1
    print("spacemouse: every check passed (%s)" % case, flush=True)
    return 0


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in ("drive", "limit", "no-device", "huge"):
        print(__doc__)
        return 2
    build, port, case = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    with tempfile.TemporaryDirectory(prefix="vpsc-spacemouse-") as tmp:
        {"drive": case_drive, "limit": case_limit, "no-device": case_no_device,
         "huge": case_huge}[case](build, port, tmp)
    return finish(case)


if __name__ == "__main__":
    sys.exit(main())
