#!/usr/bin/python3
"""`kin erm` interface check: each verb prints one JSON object with the paper's
figures; bad arguments print a usage and exit 2.  usage: kin_erm_cli_test.py PATH_TO_KIN"""
import json
import math
import subprocess
import sys

KIN = sys.argv[1]
failures = 0


def run(*args):
    p = subprocess.run([KIN, "erm", *map(str, args)], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def check(cond, what):
    global failures
    if not cond:
        failures += 1
        print("FAIL:", what)


def value(*args):
    rc, out, err = run(*args)
    check(rc == 0, f"{args}: exit {rc} {err}")
    return json.loads(out)


w = value("workspace")
check(abs(w["psi_z"] - 0.0287) <= 0.0005, f"psi_z {w['psi_z']}")
check(abs(w["psi_xy_min"] - 0.17) <= 0.005, f"psi_xy_min {w['psi_xy_min']}")
check(w["psi_min"] == w["psi_z"], "psi_min = psi_z (eq. 19)")
check(abs(w["v_max_mm_s"] - 30.4) < 0.1, f"v_max {w['v_max_mm_s']}")
check(w["l2_mm"] == 484 and w["l3_mm"] == 484, "link lengths")

e = value("errors", "--rho-mm", 200, "--rho-error-mm", 50, "--beta-deg", 30)
b = math.radians(30)
check(abs(e["phi_deg"] - math.degrees(math.atan(50 * math.sin(b) / (200 + 50 * math.cos(b))))) < 1e-9, "phi")
check(abs(e["e_mm"] - (250 - math.hypot(200 * math.sin(b), 50 + 200 * math.cos(b)))) < 1e-9, "e_beta")

g = value("gamma", "--rho-mm", 200, "--rho-error-mm", 50, "--e-alpha-mm", 3, "--beta-deg", 45)
b = math.radians(45)
check(abs(g["gamma_deg"] - math.degrees(math.atan(3 * math.cos(b) / (250 - 3 * math.sin(b))))) < 1e-9, "gamma")

t = value("tau", "--arc-mm", 17.5)
check(abs(t["tau_s"] - 0.6) < 1e-6, "tau floor")
t = value("tau", "--arc-mm", 91.2)
check(abs(t["tau_s"] - 91.2 / w["v_max_mm_s"]) < 1e-6, "tau = l / v_max")

f = value("fk", 250, -0.4, 1.5, -0.9, 0.84)
x = 484 * (math.cos(-0.4) + math.cos(1.1))
y = 484 * (math.sin(-0.4) + math.sin(1.1))
check(abs(f["wrist_mm"][0] - x) < 1e-9 and abs(f["wrist_mm"][1] - y) < 1e-9 and f["wrist_mm"][2] == 250, "fk W")
d = f["optic_dir"]
check(abs(math.hypot(*d) - 1) < 1e-12 and d[2] < 0, "optic direction is a unit vector into the patient")
check(abs(f["alpha_rad"] - 0.2) < 1e-12 and abs(f["beta_rad"] + 0.84) < 1e-12, "eq. 14")

ik = value("ik", *f["wrist_mm"])
check(ik["status"] == "ok" and abs(ik["theta2_rad"] + 0.4) < 1e-9 and abs(ik["theta3_rad"] - 1.5) < 1e-9, "ik")

for bad in (["errors", "--rho-mm", "x", "--rho-error-mm", 1, "--beta-deg", 1],
            ["errors", "--rho-mm", 200], ["gamma"], ["tau"], ["tau", "--arc-mm", "nan"],
            ["fk", 1, 2, 3], ["fk", 1, 2, 3, 4, "y"], ["bogus"], [], ["workspace", "--n2", 1],
            ["errors", "--rho-mm", 200, "--rho-error-mm", 50, "--beta-deg", 30, "--extra", 1]):
    rc, out, err = run(*bad)
    check(rc == 2 and "usage" in err and out == "", f"bad args {bad}: exit {rc}")

print(f"{0 if failures else 1} passed, {failures} failed")
sys.exit(1 if failures else 0)
