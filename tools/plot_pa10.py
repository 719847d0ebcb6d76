#!/usr/bin/env python3
"""tools/plot_pa10.py OUTDIR [EXP1_CSV EXP2_CSV]

Joint positions and manipulability over time for the PA10 experiments (the paper's
Fig. 12-15) from pa10_sim --log CSV files.  Without CSV arguments it runs
build/host/bin/pa10_sim (or $PA10_SIM) on sim_board/scenarios/pa10_exp{1,2}.json itself.
Writes OUTDIR/pa10_exp1_joints.png, pa10_exp1_manipulability.png, and the same for exp2.
"""
import csv
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_pa10: {path}: no samples")
    cols = {k: [float(r[k]) for r in rows] for k in rows[0].keys()}
    return cols


def plot(cols, name, title, outdir):
    t = cols["t"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i in range(1, 8):
        ax.plot(t, cols[f"q{i}"], label=f"q{i}")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("joint position [rad]")
    ax.set_title(f"{title}: joint positions")
    ax.legend(ncol=7, fontsize=8, loc="upper center")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, f"{name}_joints.png"), dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, cols["manipulability"], color="C3")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("manipulability (eq. 24)")
    ax.set_title(f"{title}: manipulability")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, f"{name}_manipulability.png"), dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) not in (2, 4):
        sys.exit(__doc__)
    outdir = sys.argv[1]
    os.makedirs(outdir, exist_ok=True)
    if len(sys.argv) == 4:
        csvs = sys.argv[2:4]
    else:
        sim = os.environ.get("PA10_SIM", os.path.join(ROOT, "build/host/bin/pa10_sim"))
        csvs = []
        for e in ("exp1", "exp2"):
            out = os.path.join(outdir, f"pa10_{e}.csv")
            scen = os.path.join(ROOT, "sim_board/scenarios", f"pa10_{e}.json")
            subprocess.run([sim, "--scenario", scen, "--log", out], check=True)
            csvs.append(out)
    plot(load(csvs[0]), "pa10_exp1", "Experiment 1 (cooperative, elbow q4 = 0)", outdir)
    plot(load(csvs[1]), "pa10_exp2", "Experiment 2 (constant twist towards q6 = 0)", outdir)
    print(f"plot_pa10: wrote 4 figures to {outdir}")


if __name__ == "__main__":
    main()
