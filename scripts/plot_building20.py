#!/usr/bin/python3
"""Figures of the 20-storey building study (thesis Sec. 5.2) from the CSV files
of examples/building20 (one file per scenario and controller,
building20_<scenario>_<controller>.csv):

  fig_building20_<scenario>_floor10.png   Figs. 5.29-5.32: (a) deflection and
                                          (b) absolute acceleration of the 10th floor
  fig_building20_<scenario>_energy.png    Figs. 5.33-5.36: (a) J_x(t) = int x'Qx dt,
                                          (b) J_x(T) and ||u||_2^2 normalised to the
                                          adaptive controller (ar_lqr_infinite)
  fig_building20_<scenario>_diagnostics.png  the AR controllers' deflection with their
                                          AR order, rho(A_z), alpha and fallback law

scenario = el_centro (Fig. 5.30 / 5.34), kobe (5.29 / 5.33), sine (5.31 / 5.35),
polyharmonic (5.32 / 5.36), record (a user record). The thesis marks selected
peaks with dashes; here each curve's peak |value| is given in the legend.

Usage: scripts/plot_building20.py [FOLDER] [--dir FOLDER] [--out DIR]
(FOLDER default out/building20; python3-matplotlib from Debian; the CSV
columns are documented in examples/common/building20_study.hpp, write_csv)."""
import argparse
import csv
import glob
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import plot_diagnostics  # noqa: E402

CONTROLLERS = [
    ("ar_lqr_infinite", "adaptive (AR-LQR, infinite horizon)", "C0"),
    ("lqg", "LQG", "C1"),
    ("hinf", "H-infinity", "C2"),
    ("ar_lqr_finite", "AR-LQR, finite horizon", "C4"),
    ("uncontrolled", "uncontrolled (u = 0)", "0.6"),
]
FIGS = {"kobe": ("5.29", "5.33"), "el_centro": ("5.30", "5.34"), "sine": ("5.31", "5.35"),
        "polyharmonic": ("5.32", "5.36")}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0].keys()} if rows else {}
    for r in rows:
        for k, v in r.items():
            cols[k].append(float(v))
    return cols


def peak(v):
    return max(abs(x) for x in v) if v else float("nan")


def plot_scenario(sc, runs, out):
    f1, f2 = FIGS.get(sc, ("-", "-"))
    # Figs. 5.29-5.32: 10th floor
    fig, ax = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for name, label, color in CONTROLLERS:
        if name not in runs:
            continue
        d = runs[name]
        lw = 1.4 if name == "ar_lqr_infinite" else 0.9
        ax[0].plot(d["t"], d["q10"], color=color, lw=lw, label="%s (peak %.4g m)" % (label, peak(d["q10"])))
        ax[1].plot(d["t"], d["a10"], color=color, lw=lw, label="%s (peak %.4g m/s$^2$)" % (label, peak(d["a10"])))
    ax[0].set_ylabel("deflection of the 10th floor [m]")
    ax[1].set_ylabel("absolute acceleration of the 10th floor [m/s$^2$]")
    ax[1].set_xlabel("t [s]")
    ax[0].set_title("%s: 10th floor (thesis Fig. %s)" % (sc, f1))
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    p = os.path.join(out, "fig_building20_%s_floor10.png" % sc)
    fig.savefig(p, dpi=130)
    plt.close(fig)
    print("wrote", p)

    # Figs. 5.33-5.36: J_x(t) and the final normalised values
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5), gridspec_kw={"width_ratios": [3, 2]})
    for name, label, color in CONTROLLERS:
        if name in runs:
            ax[0].plot(runs[name]["t"], runs[name]["J_x"], color=color, label=label)
    ax[0].set_xlabel("t [s]")
    ax[0].set_ylabel("J_x(t) = int x'Qx dt [J s]")
    ax[0].set_title("%s: energy index (thesis Fig. %s (a))" % (sc, f2))
    ax[0].grid(True, alpha=0.3)
    ax[0].legend(fontsize=7)
    ref = runs.get("ar_lqr_infinite")
    if ref and ref["J_x"][-1] > 0 and ref["u_norm2"][-1] > 0:
        names = [(n, l, c) for n, l, c in CONTROLLERS if n in runs and n != "uncontrolled"]
        jx = [runs[n]["J_x"][-1] / ref["J_x"][-1] for n, _, _ in names]
        u2 = [runs[n]["u_norm2"][-1] / ref["u_norm2"][-1] for n, _, _ in names]
        x = range(len(names))
        w = 0.38
        b1 = ax[1].bar([i - w / 2 for i in x], jx, w, label="J_x(T) / J_x^adapt(T)", color="C0")
        b2 = ax[1].bar([i + w / 2 for i in x], u2, w, label="||u||$_2^2$ / ||u^adapt||$_2^2$", color="C7")
        for bars in (b1, b2):
            for r in bars:
                ax[1].annotate("%.3f" % r.get_height(), (r.get_x() + r.get_width() / 2, r.get_height()),
                               ha="center", va="bottom", fontsize=7)
        ax[1].set_xticks(list(x))
        ax[1].set_xticklabels([n for n, _, _ in names], fontsize=8)
        ax[1].axhline(1.0, color="k", lw=0.6)
        ax[1].set_title("normalised to the adaptive controller (Fig. %s (b))" % f2)
        ax[1].set_ylim(0, 1.3 * max(jx + u2))
        ax[1].legend(fontsize=7, loc="upper left")
    else:
        ax[1].set_axis_off()
    fig.tight_layout()
    p = os.path.join(out, "fig_building20_%s_energy.png" % sc)
    fig.savefig(p, dpi=130)
    plt.close(fig)
    print("wrote", p)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", nargs="?", default=None, help="folder with the CSV files (default: out/building20)")
    ap.add_argument("--dir", dest="dir", default=None, help="the same as FOLDER")
    ap.add_argument("--out", default=None, help="folder for the PNG files (default: the CSV folder)")
    a = ap.parse_args()
    folder = a.dir or a.folder or "out/building20"
    out = a.out or folder
    os.makedirs(out, exist_ok=True)
    pat = re.compile(r"building20_(.+)_(ar_lqr_infinite|ar_lqr_finite|lqg|hinf|uncontrolled)\.csv$")
    by_scenario = {}
    for p in sorted(glob.glob(os.path.join(folder, "building20_*.csv"))):
        m = pat.search(os.path.basename(p))
        if m:
            by_scenario.setdefault(m.group(1), {})[m.group(2)] = read_csv(p)
    if not by_scenario:
        sys.exit("plot_building20: no building20_<scenario>_<controller>.csv in '%s' (run building20 first)" % folder)
    for sc, runs in by_scenario.items():
        plot_scenario(sc, runs, out)
        adaptive = [(label, color, runs[n]) for n, label, color in CONTROLLERS
                    if n in runs and n.startswith("ar_lqr")]
        p = plot_diagnostics.figure(os.path.join(out, "fig_building20_%s_diagnostics.png" % sc),
                                    "%s: the adaptive controllers' identification and fallback" % sc,
                                    ("q10", "deflection of the 10th floor [m]"), adaptive)
        if p:
            print("wrote", p)


if __name__ == "__main__":
    main()
