#!/usr/bin/env python3
"""ermctl joystick --device, the executable: recorded streams (files of struct input_event) and
a FIFO, through --dry-run (no bus).  Checks the frames it prints, its summary and exit status;
the frame-by-frame semantics are unit_joystick's, this is the command line around them.

usage: joystick_replay.py ERMCTL
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import threading

ERMCTL = sys.argv[1]
EV_SYN, EV_KEY, EV_ABS = 0, 1, 3
SYN_REPORT = 0
BTN_TR, BTN_TRIGGER = 0x137, 0x120
ABS_X, ABS_Y, ABS_Z, ABS_RY = 0, 1, 2, 4
REC = struct.Struct("@llHHi")  # struct input_event on 64-bit Linux: timeval, type, code, value
assert REC.size == 24, "this test assumes 64-bit Linux's 24-byte struct input_event"

failed = 0


def check(cond, what, detail=""):
    global failed
    if cond:
        print(f"ok: {what}")
    else:
        failed += 1
        print(f"FAIL: {what}\n    {detail}")


def ev(t_ms, type_, code, value):
    t_us = 7_000_000 + t_ms * 1000
    return REC.pack(t_us // 1_000_000, t_us % 1_000_000, type_, code, value)


def syn(t):
    return ev(t, EV_SYN, SYN_REPORT, 0)


def run(args, stdin_bytes=None):
    r = subprocess.run([ERMCTL, "joystick"] + args, capture_output=True, text=True, timeout=30)
    lines = [json.loads(l) for l in r.stdout.splitlines() if l.strip()]
    frames = [l for l in lines if "seq" in l]
    summary = [l for l in lines if l.get("joystick") == "end"]
    return r.returncode, frames, summary[0] if summary else {}, r.stderr


def tup(f):
    return (f["t_us"] // 1000, f["alpha"], f["beta"], f["rho"], f["deadman"])


def main():
    tmp = tempfile.mkdtemp(prefix="joystick_replay_")

    def write(name, data):
        p = os.path.join(tmp, name)
        with open(p, "wb") as f:
            f.write(data)
        return p

    # Deflect left (ABS_X -32768 -> alpha +127) and hold, then release: frames every 50 ms, the
    # stop at once at 130 ms, the end's stop.
    deflect = write("deflect.bin", ev(0, EV_KEY, BTN_TR, 1) + ev(0, EV_ABS, ABS_X, -32768) + syn(0)
                    + ev(130, EV_KEY, BTN_TR, 0) + syn(130))
    rc, frames, summary, err = run(["--device", deflect, "--dry-run"])
    want = [(0, 127, 0, 0, 1), (50, 127, 0, 0, 1), (100, 127, 0, 0, 1), (130, 0, 0, 0, 0), (130, 0, 0, 0, 0)]
    check(rc == 0 and [tup(f) for f in frames] == want, "deflect, hold, release: exact frames, exit 0",
          f"rc {rc} {frames} {err}")
    check([f["seq"] for f in frames] == [1, 2, 3, 4, 5], "sequence numbers 1..5")
    check(summary.get("end") == "end_of_file" and summary.get("frames") == 5 and summary.get("stops") == 2,
          "summary: end of file, 5 frames, 2 stops", str(summary))

    # A map file and the command line over it: a flight stick's ABS_Z (0..1023) to rho, reversed
    # on the command line, BTN_TRIGGER as the dead-man, alpha and beta off.
    mp = os.path.join(tmp, "stick.json")
    with open(mp, "w") as f:
        json.dump({"deadman": "BTN_TRIGGER", "rho": {"axis": "ABS_Z", "min": 0, "max": 1023, "dead_zone": 0.0}}, f)
    stick = write("stick.bin", ev(0, EV_KEY, BTN_TRIGGER, 1) + ev(0, EV_ABS, ABS_Z, 1023) + ev(0, EV_ABS, ABS_X, -32768)
                  + syn(0) + ev(60, EV_KEY, BTN_TRIGGER, 0) + syn(60))
    rc, frames, summary, err = run(["--device", stick, "--map", mp, "--rho", "-ABS_Z", "--dry-run"])
    check(rc == 0 and [tup(f) for f in frames] == [(0, 0, 0, -127, 1), (50, 0, 0, -127, 1), (60, 0, 0, 0, 0),
                                                   (60, 0, 0, 0, 0)],
          "map file + --rho -ABS_Z: rho full in reverse, ABS_X unmapped", f"rc {rc} {frames} {err}")
    check(summary.get("ignored") == 1, "the unmapped ABS_X is counted as ignored", str(summary))

    # Unplug mid-motion, cut inside a record: the stop at the last whole record, exit 1.
    cut = write("cut.bin", ev(0, EV_KEY, BTN_TR, 1) + ev(0, EV_ABS, ABS_Y, -32768) + syn(0) + syn(70) + b"\x01" * 11)
    rc, frames, summary, err = run(["--device", cut, "--dry-run"])
    check(rc == 1 and [tup(f) for f in frames] == [(0, 0, 127, 0, 1), (50, 0, 127, 0, 1), (70, 0, 0, 0, 0)],
          "truncated record mid-motion: the stop, exit 1", f"rc {rc} {frames} {err}")
    check(summary.get("end") == "truncated_record" and summary["rejected"]["truncated_bytes"] == 11,
          "summary names the truncation", str(summary))

    # An out-of-range axis: counted, stop, exit 1.
    oor = write("oor.bin", ev(0, EV_KEY, BTN_TR, 1) + syn(0) + ev(20, EV_ABS, ABS_X, 99999) + syn(20))
    rc, frames, summary, err = run(["--device", oor, "--dry-run"])
    check(rc == 1 and [tup(f) for f in frames] == [(0, 0, 0, 0, 1), (20, 0, 0, 0, 0), (20, 0, 0, 0, 0)]
          and summary["rejected"]["out_of_range"] == 1, "out-of-range axis: counted, stop, exit 1",
          f"rc {rc} {frames} {summary}")

    # A FIFO: live, on the wall clock.  Only what does not depend on timing is checked: motion
    # frames while held, then the release's stop and the end's stop.
    fifo = os.path.join(tmp, "stick.fifo")
    os.mkfifo(fifo)

    def writer():
        with open(fifo, "wb", buffering=0) as f:
            f.write(ev(0, EV_KEY, BTN_TR, 1) + ev(0, EV_ABS, ABS_RY, 32767) + syn(0))
            threading.Event().wait(0.12)
            f.write(ev(0, EV_KEY, BTN_TR, 0) + syn(0))

    t = threading.Thread(target=writer)
    t.start()
    rc, frames, summary, err = run(["--device", fifo, "--dry-run"])
    t.join()
    motion = [tup(f)[1:] for f in frames[:-2]]
    check(rc == 0 and len(frames) >= 3 and all(m == (0, 0, -127, 1) for m in motion)
          and [tup(f)[1:] for f in frames[-2:]] == [(0, 0, 0, 0)] * 2,
          "FIFO: rho -127 while held, then two stops, exit 0", f"rc {rc} {frames} {err}")
    gaps = [b["t_us"] - a["t_us"] for a, b in zip(frames, frames[1:-2])]
    check(all(g >= 50000 for g in gaps), "FIFO: motion frames never closer than 50 ms", str(gaps))

    print("joystick_replay: %d failed" % failed)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
