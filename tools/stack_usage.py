#!/usr/bin/env python3
"""Worst-case stack of an image from GCC's -fstack-usage / -fcallgraph-info=su output.

usage: stack_usage.py IMAGE.elf BUILD_DIR        (prints bytes on stdout)

The image's map file (IMAGE.map) lists the objects that were linked; each has a .ci call-graph
file beside it (nodes carry the function's own frame, edges its direct calls).  The figure is
the deepest path from Reset_Handler (which calls main) plus the deepest exception handler
(which may preempt it once) plus the hardware's exception frame with FP context.
Calls GCC could not resolve (virtual calls through hal/ interfaces, the scheduler's task
function pointers) are charged the deepest path among functions never called directly
(the candidates for being called through a pointer): an upper bound, not a guess.
Recursion is counted once and reported on stderr.
"""
import glob
import os
import re
import sys

NODE = re.compile(r'node:\s*\{\s*title:\s*"([^"]+)"\s*label:\s*"([^"]*)"')
EDGE = re.compile(r'edge:\s*\{\s*sourcename:\s*"([^"]+)"\s*targetname:\s*"([^"]+)"')
FRAME = re.compile(r'(\d+) bytes? \((static|dynamic|dynamic,bounded)\)')
EXCEPTION_FRAME = 26 * 4  # R0-R3, R12, LR, PC, xPSR + S0-S15, FPSCR, reserved
INDIRECT = "__indirect_call"


def linked_ci_files(elf, build):
    mapfile = elf[:-4] + ".map"
    text = open(mapfile, errors="replace").read()
    files = set()
    for lib, member in re.findall(r'^(\S+\.a)\((\S+\.obj)\)$', text, re.M):
        lib = lib if os.path.isabs(lib) else os.path.join(build, lib)
        libname = os.path.basename(lib)[3:-2]
        pattern = os.path.join(os.path.dirname(lib), "CMakeFiles", libname + ".dir", "**",
                               member[:-4] + ".ci")
        files.update(glob.glob(pattern, recursive=True))
    for obj in re.findall(r'^LOAD (\S+\.obj)$', text, re.M):
        obj = obj if os.path.isabs(obj) else os.path.join(build, obj)
        ci = obj[:-4] + ".ci"
        if os.path.exists(ci):
            files.add(ci)
    return files


def main():
    elf, build = sys.argv[1], sys.argv[2]
    frame, calls = {}, {}
    for ci in linked_ci_files(elf, build):
        text = open(ci, errors="replace").read()
        for title, label in NODE.findall(text):
            m = FRAME.search(label)
            if m:
                frame[title] = max(frame.get(title, 0), int(m.group(1)))
        for src, dst in EDGE.findall(text):
            calls.setdefault(src, set()).add(dst)

    memo, recursive = {}, set()

    def depth(fn, active, indirect_cost):
        key = (fn, indirect_cost)
        if key in memo:
            return memo[key]
        if fn in active:
            recursive.add(fn)
            return 0
        active.add(fn)
        best = 0
        for callee in calls.get(fn, ()):
            d = indirect_cost if callee == INDIRECT else depth(callee, active, indirect_cost)
            best = max(best, d)
        active.discard(fn)
        memo[key] = frame.get(fn, 0) + best
        return memo[key]

    called = {c for cs in calls.values() for c in cs}
    roots = {"Reset_Handler", "main"}
    candidates = [f for f in frame if f not in called and f not in roots
                  and not f.endswith("_Handler")]
    # Two passes: pointer targets may themselves call through pointers.
    worst_indirect = max((depth(f, set(), 0) for f in candidates), default=0)
    memo.clear()
    worst_indirect = max((depth(f, set(), worst_indirect) for f in candidates), default=0)

    thread = depth("Reset_Handler", set(), worst_indirect)
    handlers = [f for f in frame if f.endswith("_Handler") and f != "Reset_Handler"]
    isr = max((depth(h, set(), worst_indirect) for h in handlers), default=0)
    if recursive:
        print("stack_usage: recursion (counted once): " + ", ".join(sorted(recursive)),
              file=sys.stderr)
    print(thread + isr + EXCEPTION_FRAME)


if __name__ == "__main__":
    main()
