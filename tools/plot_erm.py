#!/usr/bin/python3
"""Render the ERM paper's Fig. 3, Fig. 4 and Fig. 13 from the firmware's own functions.

Every number comes from `kin erm ...` (the firmware templates in double):
  fig3_altitude_error.png    isolines of phi_beta (eq. 3), rho_e = 20 mm solid, 50 mm dashed
  fig4_insertion_error.png   isolines of |e_beta| (eq. 4), same convention
  fig13_psi_xy.png           minor semi-axis psi_xy over the workspace of eq. 18 (eqs. 10, 16)
  fig14_beta_response.png    section 6 experiment re-run on the controller (beta -48.1 -> -43.1
                             deg, rho 50 mm off, tau 0.6 s) with an ideal arm: desired, required
                             and real beta
  fig15_alpha.png            alpha during that move

usage: tools/plot_erm.py OUT_DIR [--kin build/host/bin/kin]
"""
import argparse
import json
import os
import subprocess
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from mpl_toolkits.mplot3d import Axes3D  # noqa: E402,F401  (registers the 3d projection)


def kin(binary, *args):
    out = subprocess.run([binary, "erm", *map(str, args)], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def isolines(binary, key, title, unit, path, absolute, levels):
    fig, ax = plt.subplots(figsize=(7, 5))
    for err, style in ((20, "solid"), (50, "dashed")):
        g = kin(binary, "error-grid", "--rho-error-mm", err, "--n-beta", 91, "--n-rho", 76)
        z = [[abs(v) for v in row] for row in g[key]] if absolute else g[key]
        cs = ax.contour(g["beta_deg"], g["rho_mm"], z, levels=levels, colors="k", linestyles=style,
                        linewidths=0.9)
        ax.clabel(cs, fmt="%g", fontsize=7)
        ax.plot([], [], color="k", linestyle=style, label=f"rho_e = {err} mm")
    ax.set_xlabel("beta (deg)")
    ax.set_ylabel("rho' (mm)")
    ax.set_title(f"{title} ({unit})")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def psi_figure(binary, path):
    g = kin(binary, "psi-grid", "--n2", 37, "--n3", 67)
    ws = kin(binary, "workspace")
    t2, t3, psi = g["theta2_deg"], g["theta3_deg"], g["psi_xy"]
    fig = plt.figure(figsize=(11, 4.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    n3 = len(t3) // 2  # the two branches of eq. 18 (theta3 < 0 and > 0), drawn separately
    for lo, hi in ((0, n3), (n3, len(t3))):
        xs, ys = np.meshgrid(np.array(t2), np.array(t3[lo:hi]))
        ax.plot_wireframe(xs, ys, np.array(psi[lo:hi]), rstride=3, cstride=3, linewidth=0.5, color="k")
    ax.set_xlabel("theta2 (deg)")
    ax.set_ylabel("theta3 (deg)")
    ax.set_zlabel("psi_xy (mm/rad)")
    ax.set_title("Minor semi-axis of the xy manipulability ellipse")
    ax2 = fig.add_subplot(1, 2, 2)
    for j in (0, len(t2) // 2, len(t2) - 1):
        ax2.plot(t3[:n3], [row[j] for row in psi[:n3]], label=f"theta2 = {t2[j]:.0f} deg")
        ax2.plot(t3[n3:], [row[j] for row in psi[n3:]], color=ax2.lines[-1].get_color())
    ax2.axhline(ws["psi_xy_min"], color="r", linestyle=":",
                label=f"min {ws['psi_xy_min']:.3f} mm/rad (|theta3| = 5 deg)")
    ax2.axhline(ws["psi_z"], color="b", linestyle="--", label=f"psi_z {ws['psi_z']:.4f} mm/rad")
    ax2.set_xlabel("theta3 (deg)")
    ax2.set_ylabel("psi_xy (mm/rad)")
    ax2.set_title(f"independent of theta2; l2 = l3 = {ws['l2_mm']:.0f} mm")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def experiment_figures(binary, path14, path15):
    d = kin(binary, "fig14", "--rho-true-mm", 250, "--rho-est-mm", 200, "--duration-s", 4, "--every", 5)
    t = d["t_s"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(t, d["beta_desired_deg"], "k--", label="desired spherical trajectory")
    ax.plot(t, d["beta_required_deg"], "k-.", label="required trajectory (PI output)")
    ax.plot(t, d["beta_deg"], "k-", label="real beta (wrist encoders)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("beta (deg)")
    ax.set_title(f"Fig. 14: altitude move with a 50 mm error in rho (tau = {d['tau_s']:.2f} s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path14, dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    a0 = d["alpha_deg"][0]
    ax.plot(t, [a - a0 for a in d["alpha_deg"]], "k-")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("alpha - alpha(0) (deg)")
    ax.set_title("Fig. 15: alpha held during the altitude move (ideal arm: rounding only)")
    fig.tight_layout()
    fig.savefig(path15, dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out_dir")
    p.add_argument("--kin", default="build/host/bin/kin", help="path to the kin tool")
    a = p.parse_args()
    if not os.access(a.kin, os.X_OK):
        print(f"plot_erm: kin not found or not executable: {a.kin}", file=sys.stderr)
        return 2
    os.makedirs(a.out_dir, exist_ok=True)
    outputs = [os.path.join(a.out_dir, n) for n in
               ("fig3_altitude_error.png", "fig4_insertion_error.png", "fig13_psi_xy.png",
                "fig14_beta_response.png", "fig15_alpha.png")]
    isolines(a.kin, "phi_deg", "Fig. 3: altitude error phi_beta, eq. 3", "deg", outputs[0], False,
             [0.5, 1, 2, 3, 4, 6, 8, 10, 12, 15, 20])
    isolines(a.kin, "e_mm", "Fig. 4: insertion error |e_beta|, eq. 4", "mm", outputs[1], True,
             [0.1, 0.25, 0.5, 1, 2, 3, 4, 6, 8, 10])
    psi_figure(a.kin, outputs[2])
    experiment_figures(a.kin, outputs[3], outputs[4])
    for o in outputs:
        print(o)
    return 0


if __name__ == "__main__":
    sys.exit(main())
