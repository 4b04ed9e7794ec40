#!/usr/bin/env python3
"""Compares two recordings of vpsc/operator_input (vpsc-bag export --csv) from two senders -- the Linux and
the Windows (Wine) build of one program -- for the Wine test (tests/integration/windows_wine.sh).

    compare_operator_input.py exact  LINUX.csv WINE.csv --first-sequence N --samples COUNT
    compare_operator_input.py device LINUX.csv WINE.csv --first-sequence N --position-tolerance-m D

Not compared, in either mode: every column with 'stamp' or 'time' in a part of its name (the recorder's log and
publish times, header.stamp = the bridge's receive time, the sender's send time): they differ by run.

exact (vpsc-input-send playing one scenario): both have COUNT samples numbered N, N+1, ...; every other field is
the same text -- the CSV holds doubles with 17 significant digits, so the same text is the same bits. (The
scenario's quaternions come from sin, cos and acos: MinGW-w64's C runtime rounds those differently from glibc
for some arguments, docs/testing.md; the shipped test scenario's are the same bits on both.)

device (vpsc-input-device playing one virtual-gamepad script, stepped by the real time of its ticks): samples
numbered N, N+1, ... without a gap in both; the same sequence of button and tracking states (each run of
equal packets as one); the last sample's hand positions within D metres of each other per axis.

Exit 0 with a summary line when they agree, 1 naming the first difference, 2 on a bad file or argument.
"""
import argparse
import csv
import sys

REQUIRED = ["sample_number", "header.frame_id"] + [
    f"controllers[{c}].{f}"
    for c in (0, 1)
    for f in ["tracking_valid", "buttons", "pose.position.x", "pose.position.y", "pose.position.z",
              "pose.orientation.x", "pose.orientation.y", "pose.orientation.z", "pose.orientation.w"]
]


def load(path):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"compare_operator_input: {path}: {e}")
    if not rows:
        print(f"compare_operator_input: {path}: no samples", file=sys.stderr)
        sys.exit(1)
    missing = [c for c in REQUIRED if c not in rows[0]]
    if missing:
        sys.exit(f"compare_operator_input: {path}: no column {', '.join(missing)} (the export's columns: "
                 f"{', '.join(rows[0])})")
    return rows


def not_compared(column):
    return any("stamp" in part or "time" in part for part in column.split("."))


def check_numbers(name, rows, first):
    numbers = [int(r["sample_number"]) for r in rows]
    expected = list(range(first, first + len(rows)))
    if numbers != expected:
        at = next(i for i, (a, b) in enumerate(zip(numbers, expected)) if a != b)
        fail(f"{name}: sample {at} is number {numbers[at]}, expected {expected[at]} (numbered {first}, "
             f"{first + 1}, ... without a gap)")


def fail(message):
    print(f"compare_operator_input: {message}", file=sys.stderr)
    sys.exit(1)


def exact(args, linux, wine):
    for name, rows in (("linux", linux), ("wine", wine)):
        if len(rows) != args.samples:
            fail(f"{name}: {len(rows)} samples, expected {args.samples} (the scenario's)")
        check_numbers(name, rows, args.first_sequence)
    columns = [c for c in linux[0] if not not_compared(c)]
    if set(columns) != {c for c in wine[0] if not not_compared(c)}:
        fail(f"the two exports have different columns: {sorted(set(linux[0]) ^ set(wine[0]))}")
    for i, (a, b) in enumerate(zip(linux, wine)):
        for c in columns:
            if a[c] != b[c]:
                fail(f"sample {i} (number {a['sample_number']}): {c} is {a[c]} from Linux, {b[c]} from Wine")
    skipped = [c for c in linux[0] if not_compared(c)]
    print(f"compare: {len(linux)} samples, numbers {args.first_sequence}-{args.first_sequence + len(linux) - 1} "
          f"in both; {len(columns)} fields of each the same, bit for bit; not compared: {', '.join(skipped)}")


def states(rows):
    keys = [f"controllers[{c}].{f}" for c in (0, 1) for f in ("buttons", "tracking_valid")]
    runs = []
    for r in rows:
        s = tuple(r[k] for k in keys)
        if not runs or runs[-1] != s:
            runs.append(s)
    return runs


def device(args, linux, wine):
    for name, rows in (("linux", linux), ("wine", wine)):
        check_numbers(name, rows, args.first_sequence)
    a, b = states(linux), states(wine)
    if a != b:
        at = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        fail(f"button/tracking states differ from run {at} on: Linux {a[at:at + 3]}, Wine {b[at:at + 3]} "
             f"(buttons right, tracked right, buttons left, tracked left)")
    worst = 0.0
    for c in (0, 1):
        for axis in "xyz":
            k = f"controllers[{c}].pose.position.{axis}"
            d = abs(float(linux[-1][k]) - float(wine[-1][k]))
            worst = max(worst, d)
            if d > args.position_tolerance_m:
                fail(f"the last sample's {k}: {linux[-1][k]} from Linux, {wine[-1][k]} from Wine: {d:.4f} m apart, "
                     f"more than {args.position_tolerance_m} m")
    print(f"compare: {len(linux)} and {len(wine)} samples, each numbered from {args.first_sequence} without a gap; "
          f"the same {len(a)} button/tracking states in order; last hand positions within {worst * 1000:.1f} mm")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("mode", choices=["exact", "device"])
    p.add_argument("linux")
    p.add_argument("wine")
    p.add_argument("--first-sequence", type=int, required=True)
    p.add_argument("--samples", type=int)
    p.add_argument("--position-tolerance-m", type=float)
    args = p.parse_args()
    if args.mode == "exact" and args.samples is None:
        p.error("exact needs --samples")
    if args.mode == "device" and args.position_tolerance_m is None:
        p.error("device needs --position-tolerance-m")
    linux, wine = load(args.linux), load(args.wine)
    (exact if args.mode == "exact" else device)(args, linux, wine)


if __name__ == "__main__":
    main()
