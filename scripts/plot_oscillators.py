#!/usr/bin/python3
"""Figures of the damaged-oscillators study (thesis Sec. 5.4) from the CSV
files of examples/damaged_oscillators:

  fig_5_49.png  deflections q1, q2 (adaptive vs LQR)
  fig_5_50.png  velocities q1', q2'
  fig_5_51.png  control u(t) with the damage time, the policy updates and the detection
  fig_5_52.png  cumulative cost J(t) = int x'x + u^2 dt

Usage: scripts/plot_oscillators.py [--dir out/damaged_oscillators] [--out DIR]
(python3-matplotlib from Debian; the CSV columns are documented in
examples/common/oscillators_study.hpp)."""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import plot_diagnostics  # noqa: E402

CONTROLLERS = [("policy_iteration", "adaptive (policy iteration)", "C0"), ("lqr", "LQR (k3 = 30)", "C3")]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0].keys()} if rows else {}
    for r in rows:
        for k, v in r.items():
            try:
                cols[k].append(float(v))
            except ValueError:
                cols[k].append(v)
    return cols


def damage_time(data):
    k3 = data["k3"]
    for i in range(1, len(k3)):
        if k3[i] != k3[i - 1]:
            return data["t"][i]
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", default="out/damaged_oscillators", help="folder with the CSV files (default: %(default)s)")
    ap.add_argument("--out", default=None, help="folder for the PNG files (default: --dir)")
    a = ap.parse_args()
    out = a.out or a.dir
    os.makedirs(out, exist_ok=True)
    runs = {}
    for name, label, color in CONTROLLERS:
        p = os.path.join(a.dir, "oscillators_stiffness_loss_%s.csv" % name)
        if os.path.exists(p):
            runs[name] = (read_csv(p), label, color)
    if not runs:
        sys.exit("plot_oscillators: no oscillators_stiffness_loss_*.csv in '%s' (run damaged_oscillators first)" % a.dir)
    gains = None
    gp = os.path.join(a.dir, "oscillators_stiffness_loss_policy_iteration_gains.csv")
    if os.path.exists(gp):
        gains = read_csv(gp)
    Ts = damage_time(next(iter(runs.values()))[0])

    def mark(ax):
        if Ts is not None:
            ax.axvline(Ts, color="k", ls="--", lw=1)

    written = []
    for fig_no, keys, ylabel in (("5_49", ("q1", "q2"), "deflection [m]"), ("5_50", ("v1", "v2"), "velocity [m/s]")):
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for ax, key in zip(axes, keys):
            for name, (d, label, color) in runs.items():
                ax.plot(d["t"], d[key], color=color, lw=0.9, label=label)
            mark(ax)
            ax.set_ylabel("%s: %s" % (key, ylabel))
            ax.grid(alpha=0.3)
        axes[0].legend(loc="upper right")
        axes[-1].set_xlabel("t [s]")
        fig.suptitle("Fig. %s counterpart: damaged oscillators, k3 30 -> 0.3 N/m at Ts" % fig_no.replace("_", "."))
        fig.tight_layout()
        p = os.path.join(out, "fig_%s.png" % fig_no)
        fig.savefig(p, dpi=120)
        plt.close(fig)
        written.append(p)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, (d, label, color) in runs.items():
        ax.plot(d["t"], d["u"], color=color, lw=0.9, label=label)
    mark(ax)
    if gains:
        first_u = True
        for t, o in zip(gains["t"], gains["outcome"]):
            is_det = o in ("change detected", "not positive definite") and Ts is not None and t >= Ts
            ax.axvline(t, color="C2" if is_det else "0.6", ls=":" if not is_det else "-.", lw=0.8,
                       label=("detection" if is_det else ("policy update" if first_u else None)))
            if not is_det:
                first_u = False
    ax.set_xlabel("t [s]")
    ax.set_ylabel("u [N]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("Fig. 5.51 counterpart: control (dashed: damage at Ts)")
    fig.tight_layout()
    p = os.path.join(out, "fig_5_51.png")
    fig.savefig(p, dpi=120)
    plt.close(fig)
    written.append(p)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, (d, label, color) in runs.items():
        ax.plot(d["t"], d["J"], color=color, lw=1.2, label=label)
    mark(ax)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("J(t) = int x'Qx + u'Ru dt")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="upper left")
    ax.set_title("Fig. 5.52 counterpart: cumulative cost (log scale)")
    fig.tight_layout()
    p = os.path.join(out, "fig_5_52.png")
    fig.savefig(p, dpi=120)
    plt.close(fig)
    written.append(p)
    if "policy_iteration" in runs:
        d, label, color = runs["policy_iteration"]
        p = plot_diagnostics.figure(os.path.join(out, "fig_oscillators_diagnostics.png"),
                                    "damaged oscillators: policy iteration's closed loop and fallback",
                                    ("q1", "q1 [m]"), [(label, color, d)])
        if p:
            written.append(p)
    for p in written:
        print(p)


if __name__ == "__main__":
    main()
