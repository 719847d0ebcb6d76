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

Library code has no .ci files (newlib's libm and libc, libgcc's helpers): each function the
call graph reaches but the .ci files do not describe is read from the image's disassembly
instead.  Its frame is the sum of every stack-pointer decrement in its body (push/stmdb,
vpush/vstmdb, str/strd to [sp, #-n]!, sub sp), which bounds the prologue and any later adjustment; its calls are its
bl/blx and tail-call branches to other symbols.  An indirect call (blx to a register) in such a
function is charged the pointer bound above.  Aliases GCC emits for constructors and
destructors (C1/C2, D1/D2) are taken to have the frame of their twin.
"""
import glob
import os
import re
import subprocess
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


FUNC = re.compile(r'^([0-9a-f]+) <([^>]+)>:$')
INSN = re.compile(r'^\s*[0-9a-f]+:\s+(\S+)\s*(.*)$')
REGLIST = re.compile(r'\{([^}]*)\}')
SUB_SP = re.compile(r'^(?:sp,\s*)?sp,\s*#(\d+)')
BRANCH = re.compile(r'^[0-9a-f]+\s+<([^>+]+)>')


def _regs(reglist):
    """Registers in an ARM register list, each (name, bytes): r4, lr -> 4 each; d8-d9 -> 8 each."""
    out = []
    for part in reglist.split(","):
        part = part.strip()
        m = re.match(r'^([rsd])(\d+)-[rsd](\d+)$', part)
        if m:
            n = int(m.group(3)) - int(m.group(2)) + 1
            out.append(n * (8 if m.group(1) == "d" else 4))
        elif part:
            out.append(8 if part.startswith("d") else 4)
    return sum(out)


def binary_functions(elf):
    """{symbol: (frame bytes, set of called symbols, has_indirect_call)} from the disassembly."""
    text = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf],
                          capture_output=True, text=True, check=True).stdout
    funcs, name = {}, None
    for line in text.splitlines():
        m = FUNC.match(line)
        if m:
            name = m.group(2)
            funcs[name] = [0, set(), False]
            continue
        m = INSN.match(line) if name else None
        if not m:
            continue
        op, args = m.group(1), m.group(2)
        f = funcs[name]
        if op in ("push", "push.w", "vpush") or (op in ("stmdb", "stmdb.w", "vstmdb") and args.startswith("sp!")):
            r = REGLIST.search(args)
            if r:
                f[0] += _regs(r.group(1))
        elif op.startswith("str") and re.search(r'\[sp,\s*#-(\d+)\]!', args):
            f[0] += int(re.search(r'\[sp,\s*#-(\d+)\]!', args).group(1))  # str/strd pre-decrement
        elif op in ("sub", "sub.w", "subw", "subs"):
            s = SUB_SP.match(args)
            if s and args.startswith("sp"):
                f[0] += int(s.group(1))
        elif op in ("bl", "blx", "b", "b.w", "b.n") or op.startswith("b") and op[1:3] in COND:
            t = BRANCH.match(args)
            if t and t.group(1) != name:
                f[1].add(t.group(1))
            elif op == "blx" and re.match(r'^(r\d+|ip|lr)$', args.strip()):
                f[2] = True
        elif op == "blx":
            f[2] = True
    return {k: (v[0], v[1], v[2]) for k, v in funcs.items()}


COND = {"eq", "ne", "cs", "cc", "hs", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le"}


def twin(name):
    """The other name of a constructor/destructor alias (C1 <-> C2, D1 <-> D2), or None."""
    for a, b in (("C1E", "C2E"), ("C2E", "C1E"), ("D1E", "D2E"), ("D2E", "D1E")):
        if a in name:
            return name.replace(a, b, 1)
    return None


def add_library_frames(elf, frame, static, calls):
    """Describes the reachable functions the .ci files do not, from the image (see above).

    The reader is checked on every call: for each function that has both, the frame read from
    the disassembly must equal GCC's static frame, or the figure is refused (exit 1).
    """
    binary = binary_functions(elf)
    wrong = [f"{f}: .su {frame[f]} B, disassembly {binary[f][0]} B"
             for f in sorted(static) if f in binary and binary[f][0] != frame[f]]
    if wrong:
        sys.exit("stack_usage: the disassembly reader disagrees with -fstack-usage:\n  " + "\n  ".join(wrong))
    known = set(frame)
    wanted = {c for cs in calls.values() for c in cs if c not in known and c != INDIRECT}
    from_binary = []
    while wanted:
        fn = wanted.pop()
        if fn in frame:
            continue
        alias = twin(fn)
        if alias and alias in frame:
            frame[fn] = frame[alias]
            calls[fn] = set(calls.get(alias, ()))
            continue
        if fn not in binary:
            continue  # not linked (inlined or discarded): nothing on the stack
        size, callees, indirect = binary[fn]
        frame[fn] = size
        calls[fn] = set(callees) | ({INDIRECT} if indirect else set())
        from_binary.append(fn)
        wanted.update(c for c in callees if c not in frame)
    return from_binary


def main():
    elf, build = sys.argv[1], sys.argv[2]
    frame, calls, static = {}, {}, set()
    for ci in linked_ci_files(elf, build):
        text = open(ci, errors="replace").read()
        for title, label in NODE.findall(text):
            m = FRAME.search(label)
            if m:
                frame[title] = max(frame.get(title, 0), int(m.group(1)))
                if m.group(2) == "static":
                    static.add(title)
        for src, dst in EDGE.findall(text):
            calls.setdefault(src, set()).add(dst)

    from_binary = add_library_frames(elf, frame, static, calls)
    if os.environ.get("STACK_USAGE_VERBOSE"):
        print("stack_usage: from the disassembly: " + ", ".join(
            f"{f} {frame[f]}" for f in sorted(from_binary)), file=sys.stderr)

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
