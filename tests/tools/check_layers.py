#!/usr/bin/env python3
"""The layers stay layers: the DDS-free cores (solver/) never reach up into the graph (components/).

  check_layers.py SOURCE_DIR

Fails, naming the file and line, when a file under solver/
  - includes a header that exists only under components/, or by a path into components/;
  - includes a DDS or IDL-generated header (dds/..., vpsc_msgs.h): the cores know no DDS types;
and when solver/CMakeLists.txt links a library of the graph (any add_library of components/, vpsc_msgs*,
CycloneDDS) or adds an include directory under components/, in any statement, however it is wrapped.
The node cycles (solver/**/*_cycle.*) also must not read a clock (no now(), time(), clock_gettime,
gettimeofday, dds_time, whatever the clock's alias): their callers pass the time in.
"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
CLOCK = re.compile(r'\bnow\s*\(|\btime\s*\(\s*(nullptr|NULL|0)?\s*\)|\bclock_gettime\s*\(|\bgettimeofday\s*\(|'
                   r'\bdds_time\s*\(')
STATEMENT = re.compile(r'\b(target_link_libraries|target_include_directories|include_directories|link_libraries)'
                       r'\s*\(([^)]*)\)', re.S)
ADD_LIBRARY = re.compile(r'\badd_library\s*\(\s*([A-Za-z0-9_]+)')
SOURCE_EXT = ('.cpp', '.hpp', '.h', '.c')


def headers_under(root):
    names = {}
    for dirpath, _, files in os.walk(root):
        for f in files:
            if f.endswith(SOURCE_EXT):
                names.setdefault(f, []).append(os.path.join(dirpath, f))
    return names


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    src = sys.argv[1]
    solver = os.path.join(src, 'solver')
    components = os.path.join(src, 'components')
    in_solver = headers_under(solver)
    in_components = headers_under(components)
    problems = []
    checked = 0
    for dirpath, _, files in os.walk(solver):
        for f in sorted(files):
            if not f.endswith(SOURCE_EXT):
                continue
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, src)
            checked += 1
            cycle = re.search(r'_cycle\.(cpp|hpp)$', f) is not None
            with open(path, encoding='utf-8') as fh:
                for n, line in enumerate(fh, 1):
                    m = INCLUDE.match(line)
                    if m:
                        inc = m.group(1)
                        base = os.path.basename(inc)
                        if 'components/' in inc:
                            problems.append(f'{rel}:{n}: includes "{inc}": a path into the graph (components/)')
                        elif inc.startswith('dds/') or base in ('vpsc_msgs.h', 'dds.h'):
                            problems.append(f'{rel}:{n}: includes <{inc}>: the cores know no DDS or IDL types')
                        elif base in in_components and not any(
                                p.endswith(os.sep + inc) for p in in_solver.get(base, [])):
                            hits = [p for p in in_components[base] if p.endswith(os.sep + inc)]
                            if hits:
                                problems.append(f'{rel}:{n}: includes "{inc}", which lives only under components/ '
                                                f'({os.path.relpath(hits[0], src)})')
                    if cycle and CLOCK.search(line.split('//')[0]):
                        problems.append(f'{rel}:{n}: reads a clock: a node cycle takes its time from the caller')
    graph_libs = set()
    for dirpath, _, files in os.walk(components):
        if 'CMakeLists.txt' in files:
            with open(os.path.join(dirpath, 'CMakeLists.txt'), encoding='utf-8') as fh:
                graph_libs.update(ADD_LIBRARY.findall(fh.read()))
    for dirpath, _, files in os.walk(solver):
        if 'CMakeLists.txt' not in files:
            continue
        cmake = os.path.join(dirpath, 'CMakeLists.txt')
        with open(cmake, encoding='utf-8') as fh:
            text = '\n'.join(line.split('#')[0] for line in fh.read().splitlines())
        for m in STATEMENT.finditer(text):
            n = text.count('\n', 0, m.start()) + 1
            where = os.path.relpath(cmake, src)
            for word in m.group(2).split():
                if word in graph_libs or re.fullmatch(r'vpsc_msgs\w*|CycloneDDS::\w+', word):
                    problems.append(f'{where}:{n}: {m.group(1)} names {word}, a library of the graph')
                elif 'components' in word:
                    problems.append(f'{where}:{n}: {m.group(1)} names {word}: a path into the graph')
    if checked == 0:
        problems.append(f'{solver}: no sources found (wrong source dir?)')
    for p in problems:
        print(p)
    if problems:
        print(f'check_layers: {len(problems)} problem(s)')
        return 1
    print(f'check_layers: solver/ ({checked} files) depends on nothing of components/')
    return 0


if __name__ == '__main__':
    sys.exit(main())
