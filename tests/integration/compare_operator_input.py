#!/usr/bin/env python3
"""Compares two recordings of vpsc/operator_input (vpsc-bag export --csv) from two senders -- the Linux and
the Windows (Wine) build of one program -- for the Wine test (tests/integration/windows_wine.sh).

    compare_operator_input.py exact  LINUX.csv WINE.csv --first-sequence N --samples COUNT
    compare_operator_input.py device LINUX.csv WINE.csv --first-sequence N --position-tolerance-m D
        --orientation-tolerance-rad R --min-travel-m T --max-hand-speed-m-s V --max-turn-rate-rad-s W
        --max-step-s S

In both modes, each recording on its own: every sample's header.stamp (the bridge's receive time) minus its
sender_stamp (the sender's send time) is at least 0 and under 1 s -- one host, one clock, so that is the
loopback's delay, and a sender_stamp that is not the send time (0, another clock, stale) is refused.

Not compared between the two recordings: every column with 'stamp' or 'time' in a part of its name (the
recorder's log and publish times, header.stamp, sender_stamp): they differ by run.

exact (vpsc-input-send playing one scenario): both have COUNT samples numbered N, N+1, ...; every other field is
the same text -- the CSV holds doubles with 17 significant digits, so the same text is the same bits. (The
scenario's quaternions come from sin, cos and acos: MinGW-w64's C runtime rounds those differently from glibc
for some arguments, docs/testing.md; the shipped test scenario's are the same bits on both.)

device (vpsc-input-device playing one virtual-gamepad script, stepped by the real time of its ticks):
- each recording on its own: samples numbered N, N+1, ... without a gap; no hand's position steps further
  between two packets than V x dt, and the right hand turns no more than W x dt (the params' max_hand_speed_m_s
  and max_turn_rate_rad_s), where dt = min(S, sender_stamp[i] - sender_stamp[i-2]): the sender reads tick i's
  time before it stamps packet i and tick i-1's after it stamped packet i-2, so that bounds the tick's real
  time whatever the scheduling (S, the params' max_step_s, bounds it anyway); the right hand at least T metres
  from where it started (so that the poses compared are a motion, not a rest);
- between them: the same sequence of button and tracking states (each run of equal packets as one); at the
  end of each such run (the packet before the state changes, and the last packet) both hands' positions
  within D metres per axis and their orientations within R radians; the left (camera) hand's nudge peak --
  its furthest position from its first -- within D metres.
D and R are what the timing allows: one late tick at each edge of the motion.

Exit 0 with a summary line when they agree, 1 naming the first difference, 2 on a bad file or argument.
"""
import argparse
import csv
import math
import sys

REQUIRED = ["sample_number", "header.frame_id"] + [
    f"controllers[{c}].{f}"
    for c in (0, 1)
    for f in ["tracking_valid", "buttons", "pose.position.x", "pose.position.y", "pose.position.z",
              "pose.orientation.x", "pose.orientation.y", "pose.orientation.z", "pose.orientation.w"]
] + ["header.stamp.sec", "header.stamp.nanosec", "sender_stamp.sec", "sender_stamp.nanosec"]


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


def number(name, i, row, column, kind=float):
    try:
        value = kind(row[column])
    except (TypeError, ValueError):
        value = None
    if value is None or (kind is float and not math.isfinite(value)):
        sys.exit(f"compare_operator_input: {name}: sample {i}: {column} is '{row[column]}', expected a finite "
                 f"{'integer' if kind is int else 'number'}")
    return value


def stamp_ns(name, i, row, prefix):
    return (number(name, i, row, f"{prefix}.sec", int) * 1_000_000_000 +
            number(name, i, row, f"{prefix}.nanosec", int))


def check_stamps(name, rows):
    """header.stamp - sender_stamp in [0, 1 s) for each sample: one host's clock at both ends of the loopback."""
    delays = []
    for i, r in enumerate(rows):
        delay = stamp_ns(name, i, r, "header.stamp") - stamp_ns(name, i, r, "sender_stamp")
        if not 0 <= delay < 1_000_000_000:
            fail(f"{name}: sample {i} (number {r['sample_number']}): header.stamp - sender_stamp = {delay / 1e9:.9f} s "
                 f"(header.stamp {r['header.stamp.sec']}.{int(r['header.stamp.nanosec']):09d}, sender_stamp "
                 f"{r['sender_stamp.sec']}.{int(r['sender_stamp.nanosec']):09d}): expected 0 to 1 s, one host's "
                 f"clock at both ends")
        delays.append(delay)
    return max(delays)


def fail(message):
    print(f"compare_operator_input: {message}", file=sys.stderr)
    sys.exit(1)


def exact(args, linux, wine):
    for name, rows in (("linux", linux), ("wine", wine)):
        if len(rows) != args.samples:
            fail(f"{name}: {len(rows)} samples, expected {args.samples} (the scenario's)")
        check_numbers(name, rows, args.first_sequence)
    delays = [check_stamps(name, rows) for name, rows in (("linux", linux), ("wine", wine))]
    columns = [c for c in linux[0] if not not_compared(c)]
    if set(columns) != {c for c in wine[0] if not not_compared(c)}:
        fail(f"the two exports have different columns: {sorted(set(linux[0]) ^ set(wine[0]))}")
    for i, (a, b) in enumerate(zip(linux, wine)):
        for c in columns:
            if a[c] != b[c]:
                fail(f"sample {i} (number {a['sample_number']}): {c} is {a[c]} from Linux, {b[c]} from Wine")
    skipped = [c for c in linux[0] if not_compared(c)]
    print(f"compare: {len(linux)} samples, numbers {args.first_sequence}-{args.first_sequence + len(linux) - 1} "
          f"in both; {len(columns)} fields of each the same, bit for bit; header.stamp - sender_stamp at most "
          f"{delays[0] / 1e6:.3f} and {delays[1] / 1e6:.3f} ms; not compared: {', '.join(skipped)}")


def states(rows):
    """The runs of equal button/tracking states: (state, index of the run's last sample) for each."""
    keys = [f"controllers[{c}].{f}" for c in (0, 1) for f in ("buttons", "tracking_valid")]
    runs = []
    for i, r in enumerate(rows):
        s = tuple(r[k] for k in keys)
        if runs and runs[-1][0] == s:
            runs[-1][1] = i
        else:
            runs.append([s, i])
    return runs


def position(name, i, row, c):
    return [number(name, i, row, f"controllers[{c}].pose.position.{a}") for a in "xyz"]


def orientation(name, i, row, c):
    return [number(name, i, row, f"controllers[{c}].pose.orientation.{a}") for a in "xyzw"]


def angle_between(q, r):
    """The angle (rad) of the rotation from unit quaternion q to r (either sign of each)."""
    nq, nr = math.sqrt(sum(a * a for a in q)), math.sqrt(sum(a * a for a in r))
    dot = abs(sum(a * b for a, b in zip(q, r))) / (nq * nr)
    return 2.0 * math.acos(min(1.0, dot))


def check_steps(name, rows, args):
    """No step faster than the params' limits over the longest time the tick can have taken."""
    worst = 0.0  # the largest step as a fraction of its bound
    for i in range(1, len(rows)):
        dt = args.max_step_s
        if i >= 2:
            dt = min(dt, (stamp_ns(name, i, rows[i], "sender_stamp") -
                          stamp_ns(name, i - 2, rows[i - 2], "sender_stamp")) / 1e9)
        # Slack: the steady and the wall clock's rates (NTP slews them by < 0.05 %), the stamps' 100 ns on
        # Windows, and the rounding of the integration.
        slack_s = 1e-4
        for c in (0, 1):
            step = math.dist(position(name, i, rows[i], c), position(name, i - 1, rows[i - 1], c))
            bound = args.max_hand_speed_m_s * (dt * 1.001 + slack_s)
            if step > bound:
                fail(f"{name}: sample {i} (number {rows[i]['sample_number']}): controllers[{c}] moved {step:.4f} m "
                     f"from the sample before, more than max_hand_speed_m_s {args.max_hand_speed_m_s} x {dt:.4f} s")
            worst = max(worst, step / bound)
        turn = angle_between(orientation(name, i, rows[i], 0), orientation(name, i - 1, rows[i - 1], 0))
        bound = args.max_turn_rate_rad_s * (dt * 1.001 + slack_s) + 1e-6  # acos near 1: ~1e-8 rad
        if turn > bound:
            fail(f"{name}: sample {i} (number {rows[i]['sample_number']}): controllers[0] turned {turn:.4f} rad "
                 f"from the sample before, more than max_turn_rate_rad_s {args.max_turn_rate_rad_s} x {dt:.4f} s")
        worst = max(worst, turn / bound)
    return worst


def nudge_peak(name, rows):
    start = position(name, 0, rows[0], 1)
    return max(math.dist(position(name, i, r, 1), start) for i, r in enumerate(rows))


def device(args, linux, wine):
    worst_step = []
    for name, rows in (("linux", linux), ("wine", wine)):
        check_numbers(name, rows, args.first_sequence)
        check_stamps(name, rows)
        worst_step.append(check_steps(name, rows, args))
    a, b = states(linux), states(wine)
    if [s for s, _ in a] != [s for s, _ in b]:
        at = next((i for i, (x, y) in enumerate(zip(a, b)) if x[0] != y[0]), min(len(a), len(b)))
        fail(f"button/tracking states differ from run {at} on: Linux {[s for s, _ in a[at:at + 3]]}, "
             f"Wine {[s for s, _ in b[at:at + 3]]} (buttons right, tracked right, buttons left, tracked left)")
    worst_m = worst_rad = 0.0
    for run, ((state, i), (_, j)) in enumerate(zip(a, b)):
        where = (f"the end of state run {run} of {len(a)} {state} (Linux sample {i}, number "
                 f"{linux[i]['sample_number']}; Wine sample {j}, number {wine[j]['sample_number']})")
        for c in (0, 1):
            p, q = position("linux", i, linux[i], c), position("wine", j, wine[j], c)
            for axis, u, v in zip("xyz", p, q):
                worst_m = max(worst_m, abs(u - v))
                if abs(u - v) > args.position_tolerance_m:
                    fail(f"{where}: controllers[{c}].pose.position.{axis} {u} from Linux, {v} from Wine: "
                         f"{abs(u - v):.4f} m apart, more than {args.position_tolerance_m} m")
            turn = angle_between(orientation("linux", i, linux[i], c), orientation("wine", j, wine[j], c))
            worst_rad = max(worst_rad, turn)
            if turn > args.orientation_tolerance_rad:
                fail(f"{where}: controllers[{c}]'s orientations from Linux and Wine are {turn:.4f} rad apart, more "
                     f"than {args.orientation_tolerance_rad} rad")
    peaks = [nudge_peak("linux", linux), nudge_peak("wine", wine)]
    if abs(peaks[0] - peaks[1]) > args.position_tolerance_m:
        fail(f"the left hand's nudge peak (its furthest from its first position): {peaks[0]:.4f} m from Linux, "
             f"{peaks[1]:.4f} m from Wine, more than {args.position_tolerance_m} m apart")
    travel = []
    for name, rows in (("linux", linux), ("wine", wine)):
        d = math.dist(position(name, len(rows) - 1, rows[-1], 0), position(name, 0, rows[0], 0))
        if d < args.min_travel_m:
            fail(f"{name}: the right hand moved {d:.4f} m from its first sample to its last, expected at least "
                 f"{args.min_travel_m} m")
        travel.append(d)
    print(f"compare: {len(linux)} and {len(wine)} samples, each numbered from {args.first_sequence} without a gap, "
          f"header.stamp - sender_stamp in [0, 1 s); steps at most {max(worst_step) * 100:.0f} % of the speed "
          f"limits; the same {len(a)} button/tracking states in order (right/left buttons, tracked: "
          f"{' '.join(f'{r}/{l}' + ('' if tr == tl == '1' else f'[{tr}{tl}]') for (r, tr, l, tl), _ in a)}); "
          f"at their ends hand positions within {worst_m * 1000:.1f} mm and orientations within {worst_rad:.4f} rad; "
          f"nudge peaks {peaks[0] * 1000:.1f} and {peaks[1] * 1000:.1f} mm; the right hand moved {travel[0]:.4f} and "
          f"{travel[1]:.4f} m")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("mode", choices=["exact", "device"])
    p.add_argument("linux")
    p.add_argument("wine")
    p.add_argument("--first-sequence", type=int, required=True)
    p.add_argument("--samples", type=int)
    p.add_argument("--position-tolerance-m", type=float)
    p.add_argument("--min-travel-m", type=float)
    p.add_argument("--orientation-tolerance-rad", type=float)
    p.add_argument("--max-hand-speed-m-s", type=float)
    p.add_argument("--max-turn-rate-rad-s", type=float)
    p.add_argument("--max-step-s", type=float)
    args = p.parse_args()
    if args.mode == "exact" and args.samples is None:
        p.error("exact needs --samples")
    if args.mode == "device":
        for flag in ("position_tolerance_m", "orientation_tolerance_rad", "min_travel_m", "max_hand_speed_m_s",
                     "max_turn_rate_rad_s", "max_step_s"):
            value = getattr(args, flag)
            if value is None or not math.isfinite(value) or value <= 0:
                p.error(f"device needs --{flag.replace('_', '-')} > 0 (got {value})")
    linux, wine = load(args.linux), load(args.wine)
    (exact if args.mode == "exact" else device)(args, linux, wine)


if __name__ == "__main__":
    main()
