#!/usr/bin/env python3
"""The README's package list is the list setup.sh installs (a ctest: they cannot drift apart).

    check_readme_packages.py README.md launch-scripts/setup.sh

setup.sh: every name in its bash arrays `packages=( ... )` and `node_packages=( ... )` (comments stripped).
README.md: the names in the backticks right after the word "Packages:".
Exit 0 with "readme packages: N listed, as setup.sh installs" when the two sets are equal, 1 naming what one
has and the other lacks, 2 when either list cannot be found.
"""
import re
import sys


def setup_packages(text, path):
    found = set()
    arrays = re.findall(r"^(packages|node_packages)=\((.*?)^\)", text, re.M | re.S)
    arrays += re.findall(r"^(node_packages)=\(([^)\n]*)\)", text, re.M)
    if not any(name == "packages" for name, _ in arrays):
        sys.exit(f"check_readme_packages: {path}: no 'packages=(' array found")
    for _, body in arrays:
        for line in body.splitlines():
            found.update(line.split("#", 1)[0].split())
    return found


def readme_packages(text, path):
    match = re.search(r"Packages:\s*`([^`]*)`", text)
    if not match:
        sys.exit(f"check_readme_packages: {path}: no 'Packages: `...`' list found")
    return set(match.group(1).split())


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    readme_path, setup_path = sys.argv[1:]
    with open(readme_path, encoding="utf-8") as f:
        readme = readme_packages(f.read(), readme_path)
    with open(setup_path, encoding="utf-8") as f:
        setup = setup_packages(f.read(), setup_path)
    if readme == setup:
        print(f"readme packages: {len(setup)} listed, as setup.sh installs")
        return 0
    if setup - readme:
        print(f"readme packages: {readme_path} leaves out what {setup_path} installs: "
              + " ".join(sorted(setup - readme)))
    if readme - setup:
        print(f"readme packages: {readme_path} lists what {setup_path} does not install: "
              + " ".join(sorted(readme - setup)))
    return 1


if __name__ == "__main__":
    sys.exit(main())
