"""The counted figures behind tools/bench (see that script for the keys)."""
import glob
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QEMU = ["qemu-system-arm", "-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic",
        "-monitor", "none", "-serial", "none",
        "-semihosting-config", "enable=on,target=native", "-icount", "shift=0", "-kernel"]
# Targets from the issues; the table marks each figure against them.
TARGETS = {
    "joint_pid_tick": 400,
    "erm_control_period": 6000,
    "pa10_ik_step": 40000,
    "giru_ctc_period": 5000,
}


def build(preset):
    subprocess.run(["cmake", "--preset", preset], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", "--preset", preset, "-j", os.environ.get("JOBS", "2")],
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL)


def target_instructions():
    elf = os.path.join(ROOT, "build/mps2-an386/bin/bench.elf")
    out = subprocess.run(QEMU + [elf], capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        sys.exit("bench: bench.elf failed under QEMU:\n" + out.stdout + out.stderr)
    figures = {}
    # QEMU writes the semihosting console to stderr.
    for line in (out.stdout + out.stderr).splitlines():
        w = line.split()
        if len(w) == 4 and w[0] == "bench":
            figures[w[1]] = {"mean": int(w[2]), "max": int(w[3])}
    return figures


def images():
    result = {}
    for preset in ("cortex-m4f", "mps2-an386"):
        for report in sorted(glob.glob(os.path.join(ROOT, "build", preset, "bin", "*.report.json"))):
            name = os.path.basename(report)[: -len(".report.json")]
            with open(report) as f:
                result[name] = json.load(f)
    return result


def main():
    as_json = "--json" in sys.argv[1:]
    build("cortex-m4f")
    build("mps2-an386")
    instr = target_instructions()
    result = {
        "target_instructions": {k: v["mean"] for k, v in instr.items()},
        "target_instructions_max": {k: v["max"] for k, v in instr.items()},
        "images": images(),
    }
    if as_json:
        print(json.dumps(result, indent=2, sort_keys=True))
        return
    print("Instructions per call on the emulated Cortex-M4F (qemu mps2-an386, -icount shift=0)")
    print(f"  {'task':28s} {'mean':>9s} {'max':>9s} {'target':>9s}")
    for k in sorted(instr):
        t = TARGETS.get(k)
        mark = "" if t is None else ("  ok" if instr[k]["mean"] <= t else "  OVER")
        print(f"  {k:28s} {instr[k]['mean']:9d} {instr[k]['max']:9d} {t if t else '-':>9}{mark}")
    print("\nImages (flash = text+data, RAM = data+bss incl. the stack reservation)")
    print(f"  {'image':28s} {'flash B':>9s} {'RAM B':>9s} {'stack B':>9s}")
    for name, r in sorted(result["images"].items()):
        print(f"  {name:28s} {r['flash_bytes']:9d} {r['ram_bytes']:9d} {r['stack_bytes']:9d}")


if __name__ == "__main__":
    main()
