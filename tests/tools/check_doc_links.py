#!/usr/bin/env python3
"""The docs' links resolve, and the docs state no count that ctest or CI can print (a ctest: docs.links_resolve).

    check_doc_links.py SOURCE_ROOT

Reads README.md and every docs/**/*.md under SOURCE_ROOT. Outside fenced code blocks and inline code:
- every relative link or image, [text](path), [text](path#anchor) or [text](#anchor), must name a file or folder
  that exists (relative to the page), and its #anchor a heading of that page (GitHub's anchors: lower case,
  punctuation but '-' and '_' dropped, spaces to '-', a repeated heading gets -1, -2, ...);
- no number, anywhere in a page (code blocks too), may be followed by "tests", "test cases", "test suites" or "tests cases" (optionally with one word
  between, as in "17 integration tests"): such a count changes with every test added, and `ctest -N` prints it.
Exit 0 with "doc links: N links in M pages resolve; no test counts" when all hold, 1 naming every page:line
that fails, 2 on a usage error.
"""
import os
import re
import sys

LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
COUNT = re.compile(r"\b\d[\d,.]*\s+(?:[A-Za-z-]+\s+)?(?:tests\s+cases?|test\s+cases?|test\s+suites?|tests?)\b",
                   re.I)
FENCE = re.compile(r"^\s*(```|~~~)")


def unfenced_lines(text):
    """(line number, line) for every line outside fenced code blocks."""
    in_fence = None
    for number, line in enumerate(text.splitlines(), 1):
        fence = FENCE.match(line)
        if fence:
            if in_fence is None:
                in_fence = fence.group(1)
            elif fence.group(1) == in_fence:
                in_fence = None
            continue
        if in_fence is None:
            yield number, line


def prose_lines(text):
    """(line number, line with inline code blanked) for every line outside fenced code blocks."""
    for number, line in unfenced_lines(text):
        yield number, re.sub(r"`+[^`]*`+", lambda m: " " * len(m.group(0)), line)


def slug(heading):
    text = re.sub(r"<[^>]+>", "", heading).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text, flags=re.UNICODE)
    return text.replace(" ", "-")


def anchors(path, cache={}):
    if path not in cache:
        seen = {}
        result = set()
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for _, line in unfenced_lines(text):
            m = re.match(r"^\s{0,3}#{1,6}\s+(.*?)\s*#*\s*$", line)
            if not m:
                continue
            base = slug(m.group(1))
            n = seen.get(base, 0)
            seen[base] = n + 1
            result.add(base if n == 0 else f"{base}-{n}")
        cache[path] = result
    return cache[path]


def pages(root):
    found = [os.path.join(root, "README.md")]
    for directory, _, files in os.walk(os.path.join(root, "docs")):
        found += [os.path.join(directory, f) for f in sorted(files) if f.endswith(".md")]
    return sorted(p for p in found if os.path.isfile(p))


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        print(__doc__, file=sys.stderr)
        return 2
    root = os.path.abspath(sys.argv[1])
    problems = []
    links = 0
    checked = pages(root)
    for page in checked:
        rel_page = os.path.relpath(page, root)
        with open(page, encoding="utf-8") as f:
            text = f.read()
        for number, line in enumerate(text.splitlines(), 1):  # code blocks too: a pasted ctest summary
            for m in COUNT.finditer(line):
                problems.append(f"{rel_page}:{number}: a test count ('{m.group(0)}'): ctest -N prints it; say "
                                "what is tested, not how many")
        for number, line in prose_lines(text):
            for m in LINK.finditer(line):
                target = m.group(1)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http:, https:, mailto:, file: ...
                    continue
                links += 1
                path_part, _, anchor = target.partition("#")
                target_path = os.path.normpath(os.path.join(os.path.dirname(page), path_part)) if path_part \
                    else page
                if not os.path.exists(target_path):
                    problems.append(f"{rel_page}:{number}: link '{target}': no file "
                                    f"'{os.path.relpath(target_path, root)}'")
                    continue
                if anchor:
                    if not target_path.endswith(".md") or os.path.isdir(target_path):
                        problems.append(f"{rel_page}:{number}: link '{target}': an anchor into a file that is "
                                        "not a Markdown page")
                    elif anchor not in anchors(target_path):
                        problems.append(f"{rel_page}:{number}: link '{target}': no heading with anchor "
                                        f"'#{anchor}' in {os.path.relpath(target_path, root)}")
    if problems:
        print("\n".join(problems))
        print(f"doc links: {len(problems)} problem(s) in {len(checked)} pages")
        return 1
    print(f"doc links: {links} links in {len(checked)} pages resolve; no test counts")
    return 0


if __name__ == "__main__":
    sys.exit(main())
