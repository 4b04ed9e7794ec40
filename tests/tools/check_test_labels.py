#!/usr/bin/env python3
"""Every ctest test carries exactly one kind label: unit, cli, integration or fuzz (tests/CMakeLists.txt).

A test without one is left out of every `ctest -L KIND` run, and one with two is run twice by a CI that runs
the kinds one after the other; both are refused here, naming the test.

  check_test_labels.py --ctest CTEST --build-dir DIR   list the build's tests (ctest -N --show-only=json-v1)
  check_test_labels.py --listing FILE                  read such a listing from FILE

Exit 0 when every test has exactly one kind label (it prints the count per kind), 1 when one has not, 2 on a
usage error or a listing that cannot be read.
"""
import argparse
import json
import subprocess
import sys

KINDS = ("unit", "cli", "integration", "fuzz")


def fail_to_read(message):
    print(f"check_test_labels: {message}", file=sys.stderr)
    sys.exit(2)


def read_listing(args):
    if args.listing:
        try:
            with open(args.listing, encoding="utf-8") as f:
                return json.load(f), args.listing
        except (OSError, ValueError) as e:
            fail_to_read(f"cannot read the listing {args.listing}: {e}")
    command = [args.ctest, "-N", "--show-only=json-v1"]
    run = subprocess.run(command, cwd=args.build_dir, capture_output=True, text=True)
    if run.returncode != 0:
        fail_to_read(f"'{' '.join(command)}' in {args.build_dir} exited {run.returncode}:\n"
                 f"{run.stderr}")
    try:
        return json.loads(run.stdout), f"ctest -N in {args.build_dir}"
    except ValueError as e:
        fail_to_read(f"ctest's listing is not JSON: {e}")


def labels_of(test):
    for prop in test.get("properties", []):
        if prop.get("name") == "LABELS":
            value = prop.get("value", [])
            return [value] if isinstance(value, str) else list(value)
    return []


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--listing", help="a ctest --show-only=json-v1 listing")
    source.add_argument("--build-dir", help="the build folder to list with ctest -N")
    parser.add_argument("--ctest", default="ctest", help="the ctest program (default: ctest on PATH)")
    args = parser.parse_args()

    listing, origin = read_listing(args)
    tests = listing.get("tests")
    if not isinstance(tests, list):
        print(f"check_test_labels: {origin}: no 'tests' list: not a ctest --show-only=json-v1 listing",
              file=sys.stderr)
        return 2
    if not tests:
        print(f"check_test_labels: {origin}: no tests at all (was the build configured with tests?)",
              file=sys.stderr)
        return 1
    per_kind = {kind: 0 for kind in KINDS}
    wrong = []
    for test in tests:
        kinds = [label for label in labels_of(test) if label in KINDS]
        if len(kinds) == 1:
            per_kind[kinds[0]] += 1
        elif test.get("name", "").endswith("_NOT_BUILT"):  # gtest_discover_tests' stand-in
            wrong.append(f"{test.get('name')}: the test executable is not built: build first, then list")
        elif not kinds:
            wrong.append(f"{test.get('name')}: no kind label (labels: {', '.join(labels_of(test)) or 'none'})")
        else:
            wrong.append(f"{test.get('name')}: {len(kinds)} kind labels ({', '.join(kinds)})")
    if wrong:
        for line in wrong:
            print(f"FAILED: {line}")
        print(f"check_test_labels: {len(wrong)} of {len(tests)} tests do not have exactly one of "
              f"{', '.join(KINDS)}: give each one (tests/CMakeLists.txt: vpsc_unit_test, vpsc_cli_test, "
              f"vpsc_integration_test, vpsc_integration_script)")
        return 1
    counts = ", ".join(f"{kind} {per_kind[kind]}" for kind in KINDS)
    print(f"test labels: {len(tests)} tests, each with one of {', '.join(KINDS)} ({counts})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
