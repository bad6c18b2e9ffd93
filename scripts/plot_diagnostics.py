"""The adaptive controllers' diagnostics under the response, shared by the
scripts/plot_<study>.py scripts: one figure per scenario with, for each
adaptive run, the response, the identified AR order per disturbance channel,
rho(A_z) of the identified model, the shift alpha in use and the fallback law
(reason code; 0 = nominal law), from the diagnostics columns every study CSV
ends with (docs/output_format.md, "Adaptive diagnostics columns")."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REASONS = ["none", "identification not ready", "no disturbance model", "solver failed", "non-finite input",
           "non-finite disturbance", "non-finite control", "excitation too low", "assumption violated",
           "destabilising gain", "alpha below alpha_min"]


def has_diagnostics(cols):
    return cols is not None and "fallback_reason" in cols and "alpha" in cols


def figure(path, title, response, runs):
    """runs: list of (label, color, columns dict of lists); response: (column, ylabel).
    Writes path and returns it, or None when no run carries the diagnostics."""
    runs = [r for r in runs if has_diagnostics(r[2]) and response[0] in r[2]]
    if not runs:
        return None
    fig, ax = plt.subplots(5, 1, figsize=(10, 10), sharex=True,
                           gridspec_kw={"height_ratios": [2, 1, 1, 1, 1]})
    key, ylabel = response
    used = set()
    for label, color, d in runs:
        t = d["t"]
        ax[0].plot(t, d[key], color=color, lw=0.9, label=label)
        channels = sorted(k for k in d if k.startswith("ar_order_"))
        styles = ["-", "--", ":", "-."]
        if channels:
            for i, c in enumerate(channels):
                ax[1].step(t, d[c], where="post", color=color, ls=styles[i % 4], lw=0.9,
                           label="%s, channel %s" % (label, c.split("_")[-1]))
        else:
            ax[1].step(t, d["ar_order"], where="post", color=color, lw=0.9, label=label)
        ax[2].plot(t, d["rho_z"], color=color, lw=0.9, label=label)
        ax[3].plot(t, d["alpha"], color=color, lw=0.9, label=label)
        ax[4].step(t, d["fallback_reason"], where="post", color=color, lw=0.9, label=label)
        used.update(int(v) for v in d["fallback_reason"])
    ax[0].set_ylabel(ylabel)
    ax[1].set_ylabel("AR order (FPE)")
    # A spuriously unstable window can give rho in the hundreds for a sample;
    # the axis is cut at 2 so that the values near 1, which decide the shift, stay visible.
    top = max(max(r[2]["rho_z"]) for r in runs)
    if top > 2.0:
        ax[2].set_ylim(0.0, 2.0)
        ax[2].set_ylabel("rho(A_z) (cut at 2;\nmax %.3g)" % top)
    else:
        ax[2].set_ylabel("rho(A_z)")
    ax[2].axhline(1.0, color="k", lw=0.5, ls=":")
    ax[3].set_ylabel("alpha in use")
    ax[4].set_ylabel("fallback reason")
    ticks = sorted(used | {0})
    ax[4].set_yticks(ticks)
    ax[4].set_yticklabels(["%d %s" % (c, REASONS[c] if 0 <= c < len(REASONS) else "?") for c in ticks], fontsize=7)
    ax[4].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(fontsize=7, loc="upper right")
    ax[1].legend(fontsize=7, loc="lower right")
    ax[0].set_title(title, fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
