#!/usr/bin/env python3
"""The docs' commands cannot rot: runs or checks every marked command block (a ctest: docs.commands_run).

    check_doc_commands.py --source ROOT --build BUILD_DIR [--pages PAGE ...] [--required PAGE ...]

A fenced code block is marked by an HTML comment on the line before it:
  <!-- doc-test: run -->    every command in it is run with bash from ROOT and must exit 0. `build/` at the start
                            of a word means BUILD_DIR. A comment line `#   TEXT` right after a command is output
                            the command must print (compared with runs of blanks collapsed).
  <!-- doc-test: check -->  commands that cannot run inside a test (the test command itself, installing packages,
                            the 30 s main job), checked another way: `launch-scripts/test.sh ...` must be exactly
                            the command .ci/run executes; any other program must exist and be executable, its
                            `--help` (`PROGRAM SUBCOMMAND --help` when the docs give a subcommand) must exit 0, and every --option the block gives it must appear in that help.
Pages: README.md and docs/**/*.md under ROOT (or --pages). In the --required pages (default README.md and
docs/getting-started.md) every sh/bash/shell/console block must be marked: a command there is run or checked.
Commands are split at line ends (a trailing backslash, or an indented next line as in a usage synopsis,
continues a command); `#` lines are comments. So a usage synopsis (`prog [--opt X] ...`) can be a check block.
Exit 0 with "doc commands: R run, C checked in P pages" when everything holds, 1 naming each page:line that
fails with what it printed, 2 on a usage error.
"""
import argparse
import glob
import os
import re
import shlex
import subprocess
import sys

MARK = re.compile(r"^\s*<!--\s*doc-test:\s*(run|check)\s*-->\s*$")
ANY_MARK = re.compile(r"^\s*<!--\s*doc-test")
FENCE = re.compile(r"^\s*(```|~~~)\s*([\w+-]*)")
SHELL_LANGS = {"sh", "bash", "shell", "console"}
RUN_TIMEOUT_S = 300
HELP_TIMEOUT_S = 60


def blocks(path):
    """(mark or None, language, first line number, [lines]) for every fenced block of a page."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    found = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            if ANY_MARK.match(lines[i]) and not MARK.match(lines[i]):
                found.append(("malformed", "", i + 1, [lines[i]]))
            i += 1
            continue
        fence, lang = m.group(1), m.group(2).lower()
        prev = next((lines[j] for j in range(i - 1, -1, -1) if lines[j].strip()), "")
        mark = MARK.match(prev)
        start = i + 1
        body = []
        i += 1
        while i < len(lines) and not lines[i].lstrip().startswith(fence):
            body.append(lines[i])
            i += 1
        found.append((mark.group(1) if mark else None, lang, start + 1, body))
        i += 1
    return found


def commands(body, first_line):
    """(line number, command text, [expected output lines]) of a block."""
    result = []
    pending = ""
    pending_line = None
    for offset, line in enumerate(body):
        number = first_line + offset
        stripped = line.strip()
        if pending:
            pending += " " + stripped.rstrip("\\").strip()
            if not stripped.endswith("\\"):
                result.append([pending_line, pending, []])
                pending = ""
            continue
        if not stripped:
            continue
        if line[:1].isspace() and result and not stripped.startswith("#"):  # a usage line wrapped by indenting
            result[-1][1] += " " + stripped
            continue
        if stripped.startswith("#"):
            expected = re.match(r"^#\s{2,}(\S.*)$", stripped)
            if expected and result:
                result[-1][2].append(expected.group(1).strip())
            continue
        if stripped.endswith("\\"):
            pending, pending_line = stripped.rstrip("\\").strip(), number
        else:
            result.append([number, stripped, []])
    if pending:
        result.append([pending_line, pending, []])
    return result


def with_build(command, build):
    return re.sub(r"(?<![\w./-])build/", build.rstrip("/") + "/", command)


def squash(text):
    return re.sub(r"[ \t]+", " ", text).strip()


def words(command):
    try:
        return shlex.split(command, comments=True)
    except ValueError as e:
        raise ValueError(f"cannot split the command: {e}")


def ci_command(root):
    """The launch-scripts/test.sh command .ci/run executes, as words (its `exec bash X ARGS` line)."""
    path = os.path.join(root, ".ci", "run")
    with open(path, encoding="utf-8") as f:
        for line in f:
            w = shlex.split(line, comments=True)
            if w and w[0] == "exec":
                w = w[1:]
                if w and w[0] in ("bash", "sh"):
                    w = w[1:]
                return w
    raise ValueError(f"{path}: no 'exec' line")


def run(command, root, build, expected):
    try:
        done = subprocess.run(["bash", "-c", "set -o pipefail\n" + with_build(command, build)], cwd=root,
                              capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return f"did not finish within {RUN_TIMEOUT_S} s"
    output = done.stdout + done.stderr
    if done.returncode != 0:
        return f"exit status {done.returncode}; it printed:\n{tail(output)}"
    printed = squash(done.stdout)
    missing = [e for e in expected if squash(e) not in printed]
    if missing:
        return "it did not print " + "; ".join(repr(m) for m in missing) + f"; it printed:\n{tail(done.stdout)}"
    return None


def check(command, root, build):
    w = words(with_build(command, build))
    if not w:
        return "an empty command"
    program = w[0]
    if os.path.normpath(program) == os.path.join("launch-scripts", "test.sh"):
        ci = ci_command(root)
        if [os.path.normpath(ci[0])] + ci[1:] != [os.path.normpath(program)] + w[1:]:
            return f"the docs' test command '{' '.join(w)}' is not what .ci/run runs ('{' '.join(ci)}')"
        return None
    path = program if os.path.isabs(program) else os.path.join(root, program)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        return f"no executable '{program}'"
    # `graph.sh start ...`, `vpsc-bag record ...`: the subcommand's help (graph.sh has no help before one)
    help_args = [w[1], "--help"] if len(w) > 1 and re.match(r"^[a-z][\w-]*$", w[1]) else ["--help"]
    try:
        done = subprocess.run([path] + help_args, cwd=root, capture_output=True, text=True, timeout=HELP_TIMEOUT_S,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return f"'{program} {' '.join(help_args)}' did not finish within {HELP_TIMEOUT_S} s"
    help_text = done.stdout + done.stderr
    if done.returncode != 0:
        return f"'{program} {' '.join(help_args)}' exited {done.returncode}:\n{tail(help_text)}"
    options = re.findall(r"(?<![\w-])--[A-Za-z][\w-]*", " ".join(w[1:]))  # also inside [--usage OPTIONS]
    unknown = [o for o in options if not re.search(re.escape(o) + r"(?![\w-])", help_text)]
    if unknown:
        return f"'{program} {' '.join(help_args)}' does not offer " + ", ".join(unknown)
    return None


def tail(text, lines=15):
    kept = text.rstrip().splitlines()[-lines:]
    return "\n".join("    " + line for line in kept)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--source", required=True)
    parser.add_argument("--build", required=True)
    parser.add_argument("--pages", nargs="*")
    parser.add_argument("--required", nargs="*")
    a = parser.parse_args()
    root = os.path.abspath(a.source)
    build = os.path.abspath(a.build)
    if not os.path.isdir(root) or not os.path.isdir(build):
        print(f"check_doc_commands: --source '{a.source}' and --build '{a.build}' must be directories",
              file=sys.stderr)
        return 2
    pages = [os.path.abspath(p) for p in a.pages] if a.pages else \
        [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs", "**", "*.md"),
                                                             recursive=True))
    required = {os.path.abspath(os.path.join(root, p)) for p in
                (a.required if a.required is not None else ["README.md", "docs/getting-started.md"])}
    problems = []
    ran = checked = 0
    for page in pages:
        rel = os.path.relpath(page, root)
        for mark, lang, first, body in blocks(page):
            if mark == "malformed":
                problems.append(f"{rel}:{first - 1}: '{body[0].strip()}' is not '<!-- doc-test: run -->' or "
                                "'<!-- doc-test: check -->'")
                continue
            if mark is None:
                if page in required and lang in SHELL_LANGS:
                    problems.append(f"{rel}:{first - 1}: a {lang} block without a doc-test mark (every command "
                                    "on this page is run or checked: mark it run or check)")
                continue
            for number, command, expected in commands(body, first):
                try:
                    problem = run(command, root, build, expected) if mark == "run" else check(command, root, build)
                except ValueError as e:
                    problem = str(e)
                if mark == "run":
                    ran += 1
                else:
                    checked += 1
                status = "FAILED" if problem else "ok"
                print(f"{status:6} {mark:5} {rel}:{number}: {command}", flush=True)
                if problem:
                    problems.append(f"{rel}:{number}: {command}\n  {problem}")
    if problems:
        print("\n".join(problems))
        print(f"doc commands: {len(problems)} problem(s)")
        return 1
    print(f"doc commands: {ran} run, {checked} checked in {len(pages)} pages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
