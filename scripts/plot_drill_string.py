#!/usr/bin/python3
"""Counterparts of the thesis' drill-string figures (Sec. 5.1) as PNG, drawn
from the CSV files of the `drill_string` example binary.

    scripts/plot_drill_string.py out/drill_string            # PNGs into the same folder
    scripts/plot_drill_string.py out/drill_string --out figs

Figures (each needs the CSV files of the runs it compares; missing runs are
skipped with a message):
  fig_5_3   single_friction: error of the angle of the first (a) and the
            fourth (b) body, adaptive (ar_lqr_finite) vs LQG
  fig_5_4   single_friction: J_x(t) (a) and the control voltage (b)
  fig_5_10  switched_friction: J_x(t) (a) and the control voltage (b)
  fig_5_11  switched_friction: error of the angle of the first (a) and the
            fourth (b) body
  fig_5_15_16  (if drill_string_sweep.csv exists, from --sweep) amplitude
            spectra of phi1, phi1' (Fig. 5.15) and phi3, phi3' (Fig. 5.16)
Extra controllers found in the folder (ar_lqr_infinite, lqr,
constant_voltage) are drawn as thin dotted lines (--no-extras: omitted).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import plot_diagnostics  # noqa: E402

MAIN = [("ar_lqr_finite", "adaptive (Alg. 3.3)", "-", "C0"), ("lqg", "LQG (Alg. 5.1)", "--", "C3")]
EXTRA = [("ar_lqr_infinite", "AR-LQR infinite", "C2"), ("lqr", "LQR (full state)", "C4"),
         ("constant_voltage", "u = u_d", "0.5")]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return None
    return {k: [float(r[k]) if r[k] not in ("", "ok", "stopped") else r[k] for r in rows] for k in rows[0]}


def load(folder, scenario, extras):
    runs = {}
    for name, *_ in MAIN + [(e[0],) for e in EXTRA] if extras else MAIN:
        p = os.path.join(folder, "drill_string_%s_%s.csv" % (scenario, name))
        if os.path.exists(p):
            runs[name] = read_csv(p)
    return runs


def draw(ax, runs, key, extras, ylabel):
    for name, label, style, color in MAIN:
        if name in runs:
            ax.plot(runs[name]["t"], runs[name][key], style, color=color, label=label, lw=1.4)
    if extras:
        for name, label, color in EXTRA:
            if name in runs:
                ax.plot(runs[name]["t"], runs[name][key], ":", color=color, lw=0.9, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


def pair(folder, out, scenario, stem, panels, title, extras):
    runs = load(folder, scenario, extras)
    if not any(m[0] in runs for m in MAIN):
        print("plot_drill_string: no %s runs of ar_lqr_finite/lqg in %s; %s skipped" % (scenario, folder, stem),
              file=sys.stderr)
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, (key, ylabel, sub) in zip(axes, panels):
        draw(ax, runs, key, extras, ylabel)
        ax.set_title(sub, fontsize=9)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = os.path.join(out, stem + ".png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def sweep(folder, out):
    p = os.path.join(folder, "drill_string_sweep.csv")
    if not os.path.exists(p):
        return []
    with open(p, newline="") as f:
        rows = list(csv.DictReader(f))
    by = {}
    for r in rows:
        by.setdefault(r["controller"], []).append(r)
    paths = []
    for fig_no, body in (("5_15", "1"), ("5_16", "3")):
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for ax, (key, ylabel) in zip(axes, (("amp_phi" + body, "amplitude of phi%s [rad]" % body),
                                            ("amp_w" + body, "amplitude of phi%s' [rad/s]" % body))):
            for c, rs in by.items():
                style = {"ar_lqr_finite": ("-o", "C0", "adaptive (Alg. 3.3)"), "lqg": ("--s", "C3", "LQG (Alg. 5.1)")}
                st, col, lab = style.get(c, (":", "0.55", c))
                f_ = [float(r["f_Hz"]) for r in rs]
                a_ = [float(r[key]) for r in rs]
                ax.loglog(f_, a_, st, color=col, label=lab, ms=3, lw=1.2)
            ax.set_xlabel("f [Hz]")
            ax.set_ylabel(ylabel)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle("Fig. %s counterpart: steady-state amplitude spectra of body I%s (torque at the bit)"
                     % (fig_no.replace("_", "."), body), fontsize=10)
        fig.tight_layout()
        path = os.path.join(out, "fig_%s.png" % fig_no)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", nargs="?", default=None, help="folder with the CSV files (default: out/drill_string)")
    ap.add_argument("--dir", dest="dir", default=None, help="the same as FOLDER (the option the other plot scripts take)")
    ap.add_argument("--out", help="folder for the PNG files (default: the CSV folder)")
    ap.add_argument("--no-extras", action="store_true", help="draw only the thesis' two controllers")
    a = ap.parse_args()
    a.folder = a.dir or a.folder or "out/drill_string"
    if not os.path.isdir(a.folder):
        print("plot_drill_string: no folder %s (run the drill_string binary first)" % a.folder, file=sys.stderr)
        return 2
    out = a.out or a.folder
    os.makedirs(out, exist_ok=True)
    extras = not a.no_extras
    made = []
    made.append(pair(a.folder, out, "single_friction", "fig_5_3",
                     [("eps_phi0", "eps_phi0 [rad]", "(a) error of the angle of the first body"),
                      ("eps_phi3", "eps_phi3 [rad]", "(b) error of the angle of the fourth body")],
                     "Fig. 5.3 counterpart: single friction (Table 5.3 first stage; Table 5.2 is missing)", extras))
    made.append(pair(a.folder, out, "single_friction", "fig_5_4",
                     [("J_x", "J_x(t)", "(a) objective function (5.26)"),
                      ("u", "u [V]", "(b) control voltage u = u_d + u_eps")],
                     "Fig. 5.4 counterpart: single friction", extras))
    made.append(pair(a.folder, out, "switched_friction", "fig_5_10",
                     [("J_x", "J_x(t)", "(a) objective function (5.26)"),
                      ("u", "u [V]", "(b) control voltage u = u_d + u_eps")],
                     "Fig. 5.10 counterpart: friction switched at t = 1 s (Table 5.3)", extras))
    made.append(pair(a.folder, out, "switched_friction", "fig_5_11",
                     [("eps_phi0", "eps_phi0 [rad]", "(a) error of the angle of the first body"),
                      ("eps_phi3", "eps_phi3 [rad]", "(b) error of the angle of the fourth body")],
                     "Fig. 5.11 counterpart: friction switched at t = 1 s", extras))
    made += sweep(a.folder, out)
    for scenario in ("single_friction", "switched_friction", "two_frictions"):
        runs = load(a.folder, scenario, True)
        adaptive = [(label, c, runs[n]) for n, label, c in
                    (("ar_lqr_finite", "adaptive (Alg. 3.3)", "C0"), ("ar_lqr_infinite", "AR-LQR infinite", "C2"))
                    if n in runs]
        made.append(plot_diagnostics.figure(os.path.join(out, "fig_drill_string_%s_diagnostics.png" % scenario),
                                            "%s: the adaptive controllers' identification and fallback" % scenario,
                                            ("eps_w3", "eps_w3 [rad/s] (bit speed error)"), adaptive))
    made = [m for m in made if m]
    for m in made:
        print("plot_drill_string: wrote", m)
    return 0 if made else 1


if __name__ == "__main__":
    sys.exit(main())
