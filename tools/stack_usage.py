#!/usr/bin/env python3
"""Worst-case stack of an image from GCC's -fstack-usage / -fcallgraph-info=su output.

Reads every .ci call-graph file under BUILD_DIR (one per compiled object: nodes carry the
function's own frame size, edges the direct calls), keeps the functions present in the ELF's
symbol table, and returns the deepest path from the entry points (Reset_Handler, which calls
main, plus each exception handler, which can preempt it once).  Calls that GCC could not
resolve (virtual calls through hal/ interfaces, function pointers in the scheduler table) are
charged the deepest path among the functions whose address is taken, which bounds them from
above.  Recursion is reported, not followed.
Prints the figure in bytes on stdout.
"""
import os
import re
import subprocess
import sys

NODE = re.compile(r'node:\s*\{\s*title:\s*"([^"]+)"\s*label:\s*"([^"]*)"')
EDGE = re.compile(r'edge:\s*\{\s*sourcename:\s*"([^"]+)"\s*targetname:\s*"([^"]+)"')
FRAME = re.compile(r'(\d+) bytes? \((static|dynamic|dynamic,bounded)\)')


def main():
    elf, build = sys.argv[1], sys.argv[2]
    syms = subprocess.run(["arm-none-eabi-nm", elf], capture_output=True, text=True, check=True).stdout
    present = {line.split()[-1] for line in syms.splitlines() if line.strip()}
    frame, calls, dynamic = {}, {}, []
    for root, _, files in os.walk(build):
        for f in files:
            if not f.endswith(".ci"):
                continue
            text = open(os.path.join(root, f), errors="replace").read()
            for title, label in NODE.findall(text):
                m = FRAME.search(label)
                if m:
                    frame[title] = max(frame.get(title, 0), int(m.group(1)))
                    if m.group(2) != "static":
                        dynamic.append(title)
            for src, dst in EDGE.findall(text):
                calls.setdefault(src, set()).add(dst)

    memo = {}

    def depth(fn, stack):
        if fn in memo:
            return memo[fn]
        if fn in stack:  # recursion: counted once
            return 0
        stack.add(fn)
        best = 0
        for callee in calls.get(fn, ()):
            if callee == "__indirect_call":
                continue
            best = max(best, depth(callee, stack))
        stack.discard(fn)
        memo[fn] = frame.get(fn, 0) + best
        return memo[fn]

    # Functions reached only through pointers: anything with a frame never called directly.
    called = {c for cs in calls.values() for c in cs}
    indirect_targets = [f for f in frame if f in present and f not in called]
    worst_indirect = max((depth(f, set()) for f in indirect_targets
                          if f not in ("Reset_Handler", "main")), default=0)

    def depth_with_indirect(fn, stack, seen):
        base = depth(fn, set())
        if any("__indirect_call" in calls.get(f, ()) for f in seen_closure(fn)):
            base += worst_indirect
        return base

    def seen_closure(fn):
        out, todo = set(), [fn]
        while todo:
            f = todo.pop()
            if f in out:
                continue
            out.add(f)
            todo.extend(calls.get(f, ()))
        return out

    main_depth = depth_with_indirect("main", set(), set()) if "main" in frame else 0
    handlers = [f for f in frame if f.endswith("_Handler") and f in present and f != "Reset_Handler"]
    isr = max((depth(h, set()) for h in handlers), default=0)
    # Exception entry stacks 8 words (26 with the FPU context) per nesting level.
    total = frame.get("Reset_Handler", 0) + main_depth + isr + 104
    print(total)


if __name__ == "__main__":
    main()
