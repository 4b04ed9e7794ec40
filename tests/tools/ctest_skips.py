#!/usr/bin/env python3
"""Lists the tests a ctest run skipped, with each one's reason, and fails when one was skipped that should run.

    ctest_skips.py JUNIT_XML [--allow-file FILE] [--allow 'NAME_REGEX=REASON_REGEX' ...]

JUNIT_XML is ctest's --output-junit file. A skipped test is allowed only when its name matches NAME_REGEX and
its output matches REASON_REGEX of one rule (both Python regular expressions, searched): an --allow, or a line
of --allow-file (tests/allowed-skips.txt; '#' starts a comment line). Prints
"ctest_skips: none skipped" or the list; exit 0 when every skip is allowed, 1 when one is not, 2 on bad input.
launch-scripts/test.sh runs it after ctest: setup.sh installs everything the tests need, so on a machine it
has set up a skipped test is a defect -- except where the machine itself forbids the test (tests/allowed-skips.txt).
"""
import argparse
import re
import sys
import xml.etree.ElementTree as ET


def reason_of(case):
    """The test's own words: the last output line that says 'skipped', else its last line, else ctest's."""
    out = (case.findtext("system-out") or "").strip().splitlines()
    said = [line for line in out if "skipped" in line.lower()]
    if said:
        return said[-1].strip()
    if out:
        return out[-1].strip()
    skipped = case.find("skipped")
    return skipped.get("message", "") if skipped is not None else ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("junit")
    ap.add_argument("--allow", action="append", default=[], metavar="NAME_REGEX=REASON_REGEX")
    ap.add_argument("--allow-file", metavar="FILE")
    a = ap.parse_args()
    rules = [(rule, "--allow") for rule in a.allow]
    if a.allow_file:
        try:
            with open(a.allow_file, encoding="utf-8") as f:
                for number, line in enumerate(f, 1):
                    if line.strip() and not line.lstrip().startswith("#"):
                        rules.append((line.strip(), f"{a.allow_file}:{number}"))
        except OSError as e:
            print(f"ctest_skips: --allow-file: {e}", file=sys.stderr)
            return 2
    allowed = []
    for rule, where in rules:
        name, sep, reason = rule.partition("=")
        if not sep or not name or not reason:
            print(f"ctest_skips: {where}: expected NAME_REGEX=REASON_REGEX, got '{rule}'", file=sys.stderr)
            return 2
        try:
            allowed.append((re.compile(name), re.compile(reason)))
        except re.error as e:
            print(f"ctest_skips: {where}: '{rule}' is not a regular expression: {e}", file=sys.stderr)
            return 2
    try:
        cases = ET.parse(a.junit).getroot().iter("testcase")
    except (OSError, ET.ParseError) as e:
        print(f"ctest_skips: cannot read ctest's JUnit file {a.junit}: {e}", file=sys.stderr)
        return 2

    skipped = []
    for case in cases:
        if case.get("status") in ("notrun", "disabled") or case.find("skipped") is not None:
            name, why = case.get("name", "?"), reason_of(case)
            ok = any(n.search(name) and r.search(why) for n, r in allowed)
            skipped.append((name, why, ok))
    if not skipped:
        print("ctest_skips: none skipped")
        return 0
    print(f"ctest_skips: {len(skipped)} skipped:")
    for name, why, ok in skipped:
        print(f"  {name}: {why}" + ("  [allowed: this machine forbids it]" if ok else "  [NOT ALLOWED]"))
    bad = [name for name, _, ok in skipped if not ok]
    if bad:
        print(f"ctest_skips: FAILED: {', '.join(bad)} should have run (launch-scripts/setup.sh installs what "
              "they need; see the reason above)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
