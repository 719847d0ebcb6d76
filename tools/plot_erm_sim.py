#!/usr/bin/python3
"""Plots of an erm_sim CSV log in the style of the ERM paper's Fig. 14 and Fig. 15.

  PREFIX_beta.png    desired, required and real beta (Fig. 14)
  PREFIX_alpha.png   alpha during the same run (Fig. 15), with the target
  PREFIX_rho.png     rho: true, estimate and desired (the estimator converging)

"required" is the controller's planned (PI-referred) trajectory, "real" the plant's true angle
about the true fulcrum, "measured" what the encoders gave the controller (eq. 14).

usage: tools/plot_erm_sim.py LOG.csv OUT_PREFIX [--title TEXT] [--t0 S]
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_erm_sim: {path} has no samples")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("log")
    ap.add_argument("prefix")
    ap.add_argument("--title", default="")
    ap.add_argument("--t0", type=float, default=0.0, help="time origin (e.g. the command time)")
    a = ap.parse_args()
    d = load(a.log)
    t = [x - a.t0 for x in d["t_s"]]
    suffix = f" — {a.title}" if a.title else ""

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(t, d["beta_desired_deg"], "k--", lw=1.2, label="desired")
    ax.plot(t, d["beta_required_deg"], "b-.", lw=1.0, label="required")
    ax.plot(t, d["beta_true_deg"], "r-", lw=1.3, label="real")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("beta (deg)")
    ax.set_title("Fig. 14 style: beta" + suffix)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.prefix + "_beta.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(t, d["target_alpha_deg"], "k--", lw=1.0, label="target")
    ax.plot(t, d["alpha_true_deg"], "r-", lw=1.3, label="real")
    ax.plot(t, d["alpha_measured_deg"], "g:", lw=1.0, label="measured (encoders)")
    # The paper's bound for this experiment: alpha within 0.6 deg of its value.
    a0 = d["target_alpha_deg"][0]
    ax.axhline(a0 + 0.6, color="0.6", lw=0.8, ls=":", label="paper's +-0.6 deg")
    ax.axhline(a0 - 0.6, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("alpha (deg)")
    ax.set_title("Fig. 15 style: alpha" + suffix)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.prefix + "_alpha.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(t, d["rho_true_mm"], "r-", lw=1.3, label="true rho")
    ax.plot(t, d["rho_estimate_mm"], "b-", lw=1.0, label="estimate (RLS)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("rho (mm)")
    ax.set_title("outer distance" + suffix)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.prefix + "_rho.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
