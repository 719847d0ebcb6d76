#!/usr/bin/python3
"""Plots of GIRU haptic runs (the paper's Fig. 9-12) from giru_sim CSV logs.

usage: tools/plot_giru.py OUTDIR LOG.csv [LOG.csv ...] [--scenario FILE.json]

For each log NAME.csv writes into OUTDIR:
  NAME_fig9_desired.png    the operator's command in the XY plane (Fig. 9)
  NAME_fig10_followed.png  the end effector's path (Fig. 10)
  NAME_fig11_corrected.png command vs the rule base's corrected setpoint vs the path (Fig. 11)
  NAME_fig12_error.png     Cartesian error |x_d - x| against time, automatic mode shaded (Fig. 12)
With --scenario the virtual cube's XY rectangle is drawn.  Needs matplotlib (Agg backend).
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_log(path):
    cols = {}
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        for name in r.fieldnames:
            cols[name] = []
        for row in r:
            for k, v in row.items():
                try:
                    cols[k].append(float(v))
                except ValueError:
                    cols[k].append(float("nan"))
    if "t_s" not in cols or "err_m" not in cols:
        sys.exit(f"plot_giru: {path}: not a giru_sim log (no t_s / err_m columns)")
    return cols


def cube_rect(ax, cube):
    if cube is None:
        return
    (x0, y0), (x1, y1) = cube
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "k--", lw=1, label="virtual cube")


def xy_plot(path, title, series, cube):
    fig, ax = plt.subplots(figsize=(6, 5))
    for xs, ys, style, label in series:
        ax.plot(xs, ys, style, lw=1.2, label=label)
    cube_rect(ax, cube)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("logs", nargs="+")
    ap.add_argument("--scenario", help="scenario JSON, to draw the cube")
    a = ap.parse_args()
    cube = None
    if a.scenario:
        with open(a.scenario) as f:
            sc = json.load(f)
        c = sc["cube"]
        cube = ((c["min_m"][0], c["min_m"][1]), (c["max_m"][0], c["max_m"][1]))
    os.makedirs(a.outdir, exist_ok=True)
    written = []
    for log in a.logs:
        d = read_log(log)
        name = os.path.splitext(os.path.basename(log))[0]
        out = lambda suffix: os.path.join(a.outdir, f"{name}_{suffix}.png")  # noqa: E731
        xy_plot(out("fig9_desired"), f"{name}: desired trajectory (operator)",
                [(d["x_cmd"], d["y_cmd"], "g-", "operator command")], cube)
        xy_plot(out("fig10_followed"), f"{name}: trajectory followed by the robot",
                [(d["x"], d["y"], "r-", "end effector")], cube)
        xy_plot(out("fig11_corrected"), f"{name}: correction by the rule base",
                [(d["x_cmd"], d["y_cmd"], "g-", "operator command"),
                 (d["x_d"], d["y_d"], "b-", "corrected setpoint"),
                 (d["x"], d["y"], "r:", "end effector")], cube)
        fig, ax = plt.subplots(figsize=(8, 4))
        t, e, mode = d["t_s"], d["err_m"], d["mode"]
        ax.plot(t, e, "b-", lw=1, label="|x_d - x|")
        top = max(e) if e else 1.0
        start = None
        for i, m in enumerate(mode + [0.0]):
            if m == 1.0 and start is None:
                start = i
            if m != 1.0 and start is not None:
                ax.axvspan(t[start], t[min(i, len(t) - 1)], color="orange", alpha=0.2,
                           label="automatic" if start == next(j for j, v in enumerate(mode) if v == 1.0) else None)
                start = None
        ax.set_xlabel("t (s)")
        ax.set_ylabel("Cartesian error (m)")
        ax.set_ylim(0, top * 1.1 if top > 0 else 1e-6)
        ax.set_title(f"{name}: Cartesian error (max {top:.2e} m)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        fig.savefig(out("fig12_error"), dpi=120)
        plt.close(fig)
        written += [out(s) for s in ("fig9_desired", "fig10_followed", "fig11_corrected", "fig12_error")]
    for w in written:
        print(w)


if __name__ == "__main__":
    main()
