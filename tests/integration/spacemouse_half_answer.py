#!/usr/bin/env python3
"""A spacenavd that sends half of its answer to DEV_NAME (16 of 32 bytes) and then nothing. Before the fix this
hung vpsc-input-device for good inside libspnav 1.0's wait_resp() (a blocking read() for the rest, no
timeout): no packet was ever sent, and SIGTERM did not stop it. Now: packets keep coming (the hands step,
not connected) and SIGTERM stops it. Exit 0 then, 1 otherwise.   spacemouse_half_answer.py BUILD_DIR PORT"""
import os, socket, struct, subprocess, sys, tempfile, time

build, port = sys.argv[1], int(sys.argv[2])
path = os.path.join(tempfile.mkdtemp(), "spnav.sock")
ls = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
ls.bind(path)
ls.listen(5)
udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
udp.bind(("127.0.0.1", port))
udp.settimeout(0.05)
p = subprocess.Popen([os.path.join(build, "components", "vpsc-input-device"), "--device", "spacemouse", "--to",
                      "127.0.0.1:%d" % port], env=dict(os.environ, SPNAV_SOCKET=path),
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
ok = True
try:
    while True:
        c, _ = ls.accept()
        c.settimeout(5)
        if c.recv(4):
            break
        c.close()
    c.sendall(struct.pack("<I", 0x7faa0000 | 0x5500 | 1))
    buf = b""
    while True:
        buf += c.recv(32 - len(buf))
        if len(buf) < 32:
            continue
        rr, buf = list(struct.unpack("<8i", buf)), b""
        if rr[0] & 0xffff == 0x1000:
            continue
        if rr[0] & 0xffff == 0x2000:
            c.sendall(struct.pack("<8i", *rr)[:16])
            break
        rr[7] = 0
        c.sendall(struct.pack("<8i", *rr))
    n, end = 0, time.monotonic() + 3
    while time.monotonic() < end:
        try:
            udp.recv(512)
            n += 1
        except socket.timeout:
            pass
    # 90 Hz: about 270; a hang sends none. A third of them is plenty on a loaded machine.
    if n < 90:
        print("FAILED: %d packets in the 3 s after spacenavd's half answer (90 Hz: about 270)" % n)
        ok = False
finally:
    p.terminate()
    try:
        p.wait(10)  # a connect attempt in progress ends within its bounded waits (about 2 s)
    except subprocess.TimeoutExpired:
        print("FAILED: SIGTERM did not stop vpsc-input-device within 10 s (killed)")
        ok = False
        p.kill()
        p.wait()
if ok:
    print("spacemouse: packets kept coming after half an answer (%d in 3 s) and SIGTERM stopped it" % n)
sys.exit(0 if ok else 1)
