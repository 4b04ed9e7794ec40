#!/usr/bin/env python3
"""The layers stay layers: the DDS-free cores (solver/) never reach up into the graph (components/).

  check_layers.py SOURCE_DIR

Fails, naming the file and line, when a file under solver/
  - includes a header that exists only under components/, or by a path into components/;
  - includes a DDS or IDL-generated header (dds/..., vpsc_msgs.h): the cores know no DDS types;
and when solver/CMakeLists.txt links a graph library (vpsc_node*, vpsc_bag, vpsc_msgs, CycloneDDS).
The node cycles (solver/**/*_cycle.*) also must not read a clock: their callers pass the time in.
"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
CLOCK = re.compile(r'\b(steady_clock|system_clock|high_resolution_clock)::now\b|\bclock_gettime\s*\(|\bdds_time\s*\(')
GRAPH_LIBS = re.compile(r'\b(vpsc_node_core|vpsc_node|vpsc_bag|vpsc_msgs\w*|CycloneDDS::\w+)\b')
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
                        elif base in in_components and base not in in_solver and '/' not in inc:
                            problems.append(f'{rel}:{n}: includes "{inc}", which lives only under components/ '
                                            f'({os.path.relpath(in_components[base][0], src)})')
                    if cycle and CLOCK.search(line.split('//')[0]):
                        problems.append(f'{rel}:{n}: reads a clock: a node cycle takes its time from the caller')
    cmake = os.path.join(solver, 'CMakeLists.txt')
    with open(cmake, encoding='utf-8') as fh:
        for n, line in enumerate(fh, 1):
            code = line.split('#')[0]
            m = GRAPH_LIBS.search(code)
            if m and 'target_link_libraries' in code:
                problems.append(f'solver/CMakeLists.txt:{n}: links {m.group(1)}, a library of the graph')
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
