#!/usr/bin/env python3
"""erm_sim on bad scenario files: exit status 2 and a message naming the JSON path."""
import json
import os
import subprocess
import sys
import tempfile

ERM_SIM = sys.argv[1]
GOOD = {
    "duration_s": 1.0,
    "fulcrum_mm": [600.0, 0.0, 150.0],
    "initial": {"alpha_deg": 0.0, "beta_deg": -48.1, "rho_mm": 200.0},
    "commands": [{"time_s": 0.2, "type": "voice", "word": "up"} for _ in range(4)],
}


def case(mutate, expected):
    s = json.loads(json.dumps(GOOD))
    mutate(s)
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(s, f)
        path = f.name
    try:
        r = subprocess.run([ERM_SIM, "--scenario", path, "--summary"], capture_output=True, text=True, timeout=60)
    finally:
        os.unlink(path)
    if r.returncode != 2 or expected not in r.stderr:
        sys.exit(f"FAIL: expected exit 2 and '{expected}', got {r.returncode}: {r.stderr.strip()}")
    print(f"ok: {r.stderr.strip()}")


case(lambda s: s["commands"][3].update(word="arriva"), 'commands[3].word: unknown voice word "arriva"')
case(lambda s: s.update(colour="red"), "colour: unknown key")
case(lambda s: s.pop("initial"), "initial: missing")
case(lambda s: s.update(duration_s="long"), "duration_s: must be a number")
case(lambda s: s["initial"].update(beta_deg=30.0), "initial.beta_deg: out of range")
# Not JSON at all, and arguments.
with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
    f.write("{ not json")
    bad = f.name
r = subprocess.run([ERM_SIM, "--scenario", bad], capture_output=True, text=True)
os.unlink(bad)
if r.returncode != 2 or "not valid JSON" not in r.stderr:
    sys.exit(f"FAIL: invalid JSON: {r.returncode} {r.stderr}")
r = subprocess.run([ERM_SIM, "--frobnicate"], capture_output=True, text=True)
if r.returncode != 2:
    sys.exit("FAIL: unknown argument must exit 2")
print("all bad files refused with exit status 2")
