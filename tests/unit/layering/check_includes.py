#!/usr/bin/env python3
"""firmware/ and hal/ include only firmware/ and hal/ (README "Layout"): they must build for
every board, so a quoted #include naming anything else (board/, sim_board/, tests/, a path
relative to the file that leaves the two trees) is an error.  Angle-bracket includes are the
toolchain's and Eigen's, except those that name a top-level folder of this repository.

usage: check_includes.py ROOT          check ROOT/firmware and ROOT/hal; exit 1 listing each offence
       check_includes.py --self-test   the checker against a small tree with known offences
"""
import os
import re
import sys
import tempfile

CHECKED = ("firmware", "hal")
SOURCE_EXT = (".hpp", ".h", ".cpp", ".cc", ".c", ".inc", ".in")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def offences(root):
    """Yields (file relative to root, line number, included name) for each include outside."""
    top_level = {d for d in os.listdir(root) if os.path.isdir(os.path.join(root, d))}
    for tree in CHECKED:
        for dirpath, _, files in os.walk(os.path.join(root, tree)):
            for name in sorted(files):
                if not name.endswith(SOURCE_EXT):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root)
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        kind, included = m.groups()
                        first = included.split("/")[0]
                        if kind == "<":
                            if first in top_level and first not in CHECKED:
                                yield rel, number, included
                            continue
                        # Quoted: the project's includes are root-relative ("firmware/...");
                        # one relative to the including file must exist there and stay inside.
                        parts = included.split("/")
                        if parts[0] in CHECKED and ".." not in parts:
                            continue
                        beside = os.path.normpath(os.path.join(os.path.dirname(rel), included))
                        if beside.split(os.sep)[0] in CHECKED and os.path.isfile(os.path.join(root, beside)):
                            continue
                        yield rel, number, included


def check(root):
    found = list(offences(root))
    for rel, number, included in found:
        print(f"{rel}:{number}: includes \"{included}\", outside firmware/ and hal/")
    return found


def self_test():
    with tempfile.TemporaryDirectory() as root:
        files = {
            "firmware/core/a.hpp": '#include "firmware/core/b.hpp"\n#include <cstdint>\n#include <Eigen/Core>\n',
            "firmware/core/b.hpp": '#include "hal/clock.hpp"\n#include "b_detail.hpp"\n',
            "firmware/core/b_detail.hpp": "\n",
            "hal/clock.hpp": "#pragma once\n",
            "firmware/erm/bad.cpp": '#include "sim_board/plant/motor.hpp"\n'
                                    '  #  include "board/stm32f4/bxcan.hpp"\n'
                                    '#include "../../tests/x.hpp"\n'
                                    '#include <sim_board/can/bus.hpp>\n'
                                    '#include "firmware/../sim_board/y.hpp"\n',
            "hal/bad.hpp": '#include "tests/support/z.hpp"\n#include "missing_here.hpp"\n',
            "sim_board/plant/motor.hpp": "\n",
        }
        for rel, text in files.items():
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        got = sorted((rel, number) for rel, number, _ in offences(root))
        want = sorted([("firmware/erm/bad.cpp", n) for n in (1, 2, 3, 4, 5)] + [("hal/bad.hpp", 1), ("hal/bad.hpp", 2)])
        if got != want:
            print(f"self-test FAILED: found {got}, expected {want}")
            return 1
    print(f"self-test: {len(want)} offences found, none in the clean files")
    return 0


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        sys.exit(self_test())
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    root = sys.argv[1]
    if not all(os.path.isdir(os.path.join(root, t)) for t in CHECKED):
        print(f"check_includes: {root} has no firmware/ and hal/")
        sys.exit(2)
    bad = check(root)
    print(f"check_includes: {len(bad)} include(s) outside firmware/ and hal/")
    sys.exit(1 if bad else 0)
