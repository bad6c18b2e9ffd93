#!/usr/bin/python3
"""Figures of the beam-under-a-moving-load study (thesis Sec. 5.3) from the CSV
files of examples/beam_moving_load, one PNG per scenario:

  fig_5_41.png  accelerating        (a) J(t), (b) controls of the four dampers
  fig_5_43.png  constant_speed
  fig_5_45.png  decelerating_stop
  fig_5_47.png  stop_and_go

(a) shows the passive, adaptive (Lyapunov switching) and open-loop optimal
costs as in the thesis, plus clipped LQR and skyhook when present; (b) the
adaptive and optimal controls u_j in [-1, 1].

Usage: scripts/plot_beam.py [--dir out/beam_moving_load] [--out DIR]
(python3-matplotlib from Debian; the CSV columns are documented in
examples/common/beam_study.hpp)."""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import plot_diagnostics  # noqa: E402

SCENARIOS = [("accelerating", "5_41"), ("constant_speed", "5_43"), ("decelerating_stop", "5_45"),
             ("stop_and_go", "5_47")]
COST_STYLE = [("passive", "passive (u = 1)", "C3", "-"), ("lyapunov_switching", "adaptive", "C0", "-"),
              ("open_loop_optimal", "optimal (open loop)", "k", "--"), ("clipped_lqr", "clipped LQR", "C4", ":"),
              ("skyhook", "skyhook", "C2", ":")]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0].keys()} if rows else {}
    for r in rows:
        for k, v in r.items():
            cols[k].append(float(v))
    return cols


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", default="out/beam_moving_load", help="folder with the CSV files (default: %(default)s)")
    ap.add_argument("--out", default=None, help="folder for the PNG files (default: --dir)")
    a = ap.parse_args()
    out = a.out or a.dir
    os.makedirs(out, exist_ok=True)
    written = []
    for scen, fig_no in SCENARIOS:
        runs = {}
        for name, label, color, ls in COST_STYLE:
            p = os.path.join(a.dir, "beam_%s_%s.csv" % (scen, name))
            if os.path.exists(p):
                runs[name] = read_csv(p)
        if not runs:
            continue
        m = sum(1 for k in next(iter(runs.values())).keys() if k.startswith("u"))
        fig = plt.figure(figsize=(11, 6.5))
        gs = fig.add_gridspec(m, 2, width_ratios=[1.1, 1])
        ax = fig.add_subplot(gs[:, 0])
        for name, label, color, ls in COST_STYLE:
            if name in runs:
                d = runs[name]
                ax.plot(d["t"], d["J"], color=color, ls=ls, lw=1.3, label=label)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("J(t) = int_0^t int_0^L w^2 dxi dt  [m^2 s]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
        ax.set_title("(a) performance")
        for j in range(m):
            axu = fig.add_subplot(gs[j, 1])
            for name, label, color, ls in COST_STYLE[1:3]:
                if name in runs:
                    d = runs[name]
                    axu.step(d["t"], d["u%d" % (j + 1)], where="post", color=color, ls=ls, lw=0.9, label=label)
            axu.set_ylim(-1.15, 1.15)
            axu.set_ylabel("u%d" % (j + 1))
            axu.grid(alpha=0.3)
            if j == 0:
                axu.set_title("(b) control of the dampers")
                axu.legend(loc="lower right", fontsize=7)
            if j == m - 1:
                axu.set_xlabel("t [s]")
            else:
                axu.tick_params(labelbottom=False)
        fig.suptitle("Fig. %s counterpart: beam under a moving load, scenario '%s'" % (fig_no.replace("_", "."), scen))
        fig.tight_layout()
        p = os.path.join(out, "fig_%s.png" % fig_no)
        fig.savefig(p, dpi=120)
        plt.close(fig)
        written.append(p)
        if "lyapunov_switching" in runs:
            p = plot_diagnostics.figure(os.path.join(out, "fig_beam_%s_diagnostics.png" % scen),
                                        "beam '%s': Lyapunov switching's identification and fallback" % scen,
                                        ("w_mid", "w(L/2) [m]"), [("adaptive (LS)", "C0", runs["lyapunov_switching"])])
            if p:
                written.append(p)
    if not written:
        sys.exit("plot_beam: no beam_<scenario>_<controller>.csv in '%s' (run beam_moving_load first)" % a.dir)
    for p in written:
        print(p)


if __name__ == "__main__":
    main()
