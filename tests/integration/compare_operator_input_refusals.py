#!/usr/bin/env python3
"""compare_operator_input.py device must refuse doctored Windows recordings and accept the genuine one (a ctest).

    compare_operator_input_refusals.py DATA_DIR

DATA_DIR (tests/data/wine-compare): device_linux.csv and device_wine.csv, a genuine pair recorded by
tests/integration/windows_wine.sh (keep=1) from params/input-devices/gamepad.yaml; device_wine_wrong_poses.csv,
a Wine run doctored by the review (camera hand 0.5 m off throughout, the right hand leaping 30 cm every other
packet, turned 90 degrees). The other doctored recordings are made here from the genuine one, one fault each.
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
data = sys.argv[1] if len(sys.argv) == 2 else sys.exit("usage: compare_operator_input_refusals.py DATA_DIR")
# The limits of params/input-devices/gamepad.yaml the recordings were made with, and windows_wine.sh's tolerances.
FLAGS = ["--first-sequence", "4000", "--position-tolerance-m", "0.05", "--orientation-tolerance-rad", "0.3",
         "--min-travel-m", "0.2", "--max-hand-speed-m-s", "1.0", "--max-turn-rate-rad-s", "6.283",
         "--max-step-s", "0.1"]


def read(name):
    with open(os.path.join(data, name), newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def compare(linux, wine):
    r = subprocess.run([sys.executable, os.path.join(here, "compare_operator_input.py"), "device", linux, wine]
                       + FLAGS, capture_output=True, text=True)
    return r.returncode, (r.stdout + r.stderr).strip()


failures = []
linux_csv, wine_csv = os.path.join(data, "device_linux.csv"), os.path.join(data, "device_wine.csv")
rc, out = compare(linux_csv, wine_csv)
print(f"genuine pair: exit {rc}: {out}")
if rc != 0:
    failures.append("the genuine pair was refused")

columns, genuine = read("device_wine.csv")


def nudge_further(rows):
    """The camera hand nudged 2.5 times as far, back to the genuine pose over the nudge's last 10 packets (within
    the speed limit): only its peak differs, not where it is when the nudge ends."""
    nudging = [i for i, r in enumerate(rows) if int(r["controllers[1].buttons"]) & 2]
    first, last = nudging[0], nudging[-1]
    rest = float(rows[0]["controllers[1].pose.position.z"])
    for i in range(first, last + 1):
        factor = 2.5 if i < last - 10 else 1.0 + 1.5 * (last - i) / 10
        z = float(rows[i]["controllers[1].pose.position.z"])
        rows[i]["controllers[1].pose.position.z"] = repr(rest + (z - rest) * factor)


def camera_off(rows):
    for r in rows:
        r["controllers[1].pose.position.z"] = repr(float(r["controllers[1].pose.position.z"]) + 0.5)


def leap(rows):  # one packet 30 cm off, in the middle of the stick's motion
    r = rows[len(rows) // 4]
    r["controllers[0].pose.position.y"] = repr(float(r["controllers[0].pose.position.y"]) - 0.3)


def turned(rows):  # the right hand turned 90 degrees about x throughout
    for r in rows:
        r.update({"controllers[0].pose.orientation.x": repr(math.sqrt(0.5)), "controllers[0].pose.orientation.y": "0",
                  "controllers[0].pose.orientation.z": "0", "controllers[0].pose.orientation.w": repr(math.sqrt(0.5))})


def turned_at_the_end(rows):  # the right hand turned 90 degrees over the last 200 packets (within the turn rate)
    n = 200
    for k, r in enumerate(rows[-n:]):
        half = math.pi / 4 * (k + 1) / n
        r.update({"controllers[0].pose.orientation.x": repr(math.sin(half)), "controllers[0].pose.orientation.y": "0",
                  "controllers[0].pose.orientation.z": "0", "controllers[0].pose.orientation.w": repr(math.cos(half))})


def sender_zero(rows):
    rows[100]["sender_stamp.sec"] = rows[100]["sender_stamp.nanosec"] = "0"


def sender_after_receive(rows):  # sent after it was received: another clock
    r = rows[100]
    r["sender_stamp.sec"] = str(int(r["header.stamp.sec"]) + 1)


def sender_stale(rows):  # 2 s before it was received
    r = rows[100]
    r["sender_stamp.sec"] = str(int(r["header.stamp.sec"]) - 2)


# (file, doctoring, which side, what the refusal must name)
cases = [
    ("device_wine_wrong_poses.csv", None, "wine", "moved 0.3000 m from the sample before"),
    ("camera hand 0.5 m off", camera_off, "wine", "controllers[1].pose.position.z"),
    ("right hand leaps 30 cm once", leap, "wine", "controllers[0] moved"),
    ("right hand turned 90 degrees", turned, "wine", "controllers[0]'s orientations"),
    ("right hand turns 90 degrees slowly at the end", turned_at_the_end, "wine", "controllers[0]'s orientations"),
    ("the nudge 2.5 times as far", nudge_further, "wine", "nudge peak"),
    ("Wine sender_stamp 0", sender_zero, "wine", "header.stamp - sender_stamp"),
    ("Linux sender_stamp 0", sender_zero, "linux", "linux: sample 100"),
    ("sender_stamp after the receive time", sender_after_receive, "wine", "header.stamp - sender_stamp = -"),
    ("sender_stamp 2 s before the receive time", sender_stale, "wine", "header.stamp - sender_stamp = 2."),
]
with tempfile.TemporaryDirectory() as tmp:
    for what, doctor, side, expected in cases:
        linux, wine = linux_csv, wine_csv
        if doctor is None:
            path = os.path.join(data, what)
        else:
            cols, rows = read("device_wine.csv" if side == "wine" else "device_linux.csv")
            doctor(rows)
            path = os.path.join(tmp, "doctored.csv")
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=cols)
                w.writeheader()
                w.writerows(rows)
        if side == "wine":
            wine = path
        else:
            linux = path
        rc, out = compare(linux, wine)
        ok = rc == 1 and expected in out
        print(f"{what}: exit {rc}: {out}" + ("" if ok else f"  <-- expected exit 1 naming '{expected}'"))
        if not ok:
            failures.append(what)
if failures:
    sys.exit(f"compare_operator_input_refusals: FAILED: {'; '.join(failures)}")
print(f"compare_operator_input_refusals: the genuine pair accepted, every doctored recording refused ({len(cases)})")
