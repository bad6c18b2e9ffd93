#!/usr/bin/python3
"""ctest check of a study's adaptive diagnostics (docs/output_format.md,
"Adaptive diagnostics columns" and the run object's "fallback_rates"), on the
files of a --quick --json run:

  check_diagnostics.py SUMMARY.json CSV_FOLDER CSV_PREFIX

Properties checked, each from its definition rather than from a stored value:
  * every run with controller updates has fallback_rates with "any" and every
    FallbackReason key, each in [0, 1]; the reason shares sum to 1 and
    any = 1 - none;
  * every time-series CSV ends with the diagnostics columns and the fault
    columns (0 in a run without --fault); codes are
    integers 0..10; ar_order is the sum of the per-channel orders, and every
    channel order is 0 while ar_order is 0; rho_z >= 0; a discrete AR row on
    its nominal law has alpha = 1 when rho_z < beta and 0 < alpha <= beta /
    rho_z when rho_z >= beta (Algorithm 3.4 step 7 for ar_lqr_infinite; the
    cached grid rounds alpha down);
  * the shares recounted from the CSV rows (every row but the last, which
    has no update) equal the JSON's fallback_rates, for files written with
    stride 1;
  * an AR controller's first rows are "identification not ready" with no
    model, and its first model appears within one sample of S_min;
  * every control column (u, u1.., u_eps) is finite at every row, faults
    or not.
Exit status 0 when all hold, 1 with the failures listed otherwise."""
import csv
import glob
import json
import math
import os
import re
import sys

KEYS = ["none", "identification_not_ready", "no_disturbance_model", "solver_failed", "non_finite_input",
        "non_finite_disturbance", "non_finite_control", "excitation_too_low", "assumption_violated",
        "destabilising_gain", "alpha_below_minimum"]
TAIL = ["rho_z", "rho_cl", "alpha", "fallback_reason", "faults", "deadline_missed"]
AR = ("ar_lqr_infinite", "ar_lqr_finite")


def main(argv):
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    summary, folder, prefix = argv[1:]
    with open(summary) as f:
        j = json.load(f)
    settings = j.get("settings", {})
    beta = settings.get("beta")
    s_min = settings.get("S_min")
    fails = []
    rates = {}
    for r in j["runs"]:
        name = "%s/%s" % (r["scenario"], r["controller"])
        fr = r.get("fallback_rates")
        if fr is None:
            continue
        rates[(r["scenario"], r["controller"])] = fr
        missing = [k for k in ["any"] + KEYS if k not in fr]
        if missing:
            fails.append("%s: fallback_rates lacks %s" % (name, missing))
            continue
        if any(not (0.0 <= fr[k] <= 1.0) for k in fr):
            fails.append("%s: a share outside [0, 1]: %s" % (name, fr))
        total = sum(fr[k] for k in KEYS)
        if abs(total - 1.0) > 1e-12:
            fails.append("%s: reason shares sum to %.17g" % (name, total))
        if abs(fr["any"] - (1.0 - fr["none"])) > 1e-12:
            fails.append("%s: any = %.17g but 1 - none = %.17g" % (name, fr["any"], 1.0 - fr["none"]))
    if not rates:
        fails.append("no run has fallback_rates")

    files = sorted(glob.glob(os.path.join(folder, prefix + "*.csv")))
    checked = 0
    for path in files:
        base = os.path.basename(path)[len(prefix):-4]
        match = [(s, c) for (s, c) in rates if base == "%s_%s" % (s, c)]
        with open(path, newline="") as f:
            rd = csv.reader(f)
            header = next(rd)
            if "fallback_reason" not in header:
                continue  # not a time series (the gains file, the sweep)
            rows = [[float(v) for v in row] for row in rd]
        checked += 1
        col = {n: i for i, n in enumerate(header)}
        start = col["ar_order"]
        channels = [n for n in header[start + 1:] if n.startswith("ar_order_")]
        if header[start + 1 + len(channels):] != TAIL:
            fails.append("%s: diagnostics and fault columns %s are not last" % (base, header[start:]))
            continue
        controller = match[0][1] if match else ""
        # The controller never returns NaN, whatever the faults: every control column is finite.
        ucols = [i for i, n in enumerate(header) if re.fullmatch(r"u(\d+|_eps)?", n)]
        for k, row in enumerate(rows):
            bad = [header[i] for i in ucols if not math.isfinite(row[i])]
            if bad:
                fails.append("%s row %d: control %s not finite" % (base, k, bad))
                break
        if not settings.get("faults"):  # no --fault: the fault columns are 0 throughout
            if any(row[col["faults"]] != 0 or row[col["deadline_missed"]] != 0 for row in rows):
                fails.append("%s: fault columns not 0 in a run without --fault" % base)
        for k, row in enumerate(rows):
            code = row[col["fallback_reason"]]
            if code != int(code) or not 0 <= code < len(KEYS):
                fails.append("%s row %d: fallback_reason %r" % (base, k, code))
                break
            n = row[start]
            per = [row[col[c]] for c in channels]
            if channels and sum(per) != n:
                fails.append("%s row %d: channel orders %s do not sum to ar_order %g" % (base, k, per, n))
                break
            if n == 0 and any(per):
                fails.append("%s row %d: channel orders %s without a model" % (base, k, per))
                break
            rho, alpha = row[col["rho_z"]], row[col["alpha"]]
            if rho < 0:
                fails.append("%s row %d: rho_z = %g" % (base, k, rho))
                break
            if controller == "ar_lqr_infinite" and beta and n > 0 and code == 0:
                ok = alpha == 1.0 if rho < beta else 0.0 < alpha <= beta / rho * (1 + 1e-12)
                if not ok:
                    fails.append("%s row %d: alpha %.17g with rho_z %.17g, beta %g" % (base, k, alpha, rho, beta))
                    break
        if not match:
            continue
        fr = rates[match[0]]
        updates = rows[:-1]
        # The JSON counts the run's updates; a stride-1 file has one row more.
        counts = [0] * len(KEYS)
        for row in updates:
            counts[int(row[col["fallback_reason"]])] += 1
        n_upd = len(updates)
        if n_upd > 0 and fr:
            for c, key in enumerate(KEYS):
                if abs(counts[c] / n_upd - fr[key]) > 1e-12:
                    # A strided file cannot be recounted; say so once.
                    fails.append("%s: %s share %.6g in the CSV, %.6g in the JSON (is the file strided?)"
                                 % (base, key, counts[c] / n_upd, fr[key]))
                    break
        if controller in AR and s_min and rows:
            first = next((k for k, row in enumerate(rows) if row[start] > 0), None)
            if first is None:
                fails.append("%s: no AR model during the run" % base)
            else:
                lead = rows[:first]
                if any(int(row[col["fallback_reason"]]) != 1 for row in lead):
                    fails.append("%s: a row before the first model is not 'identification not ready'" % base)
                if not s_min - 1 <= first <= s_min + 1:
                    fails.append("%s: first model at row %d, S_min = %d" % (base, first, s_min))
    if checked == 0:
        fails.append("no time-series CSV with diagnostics columns in %s (prefix %s)" % (folder, prefix))
    for f in fails:
        print("FAIL:", f)
    print("check_diagnostics: %d runs with fallback_rates, %d time series checked, %d failures"
          % (len(rates), checked, len(fails)))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
