#!/usr/bin/python3
"""ctest check that a study binary's --json summary says nothing that
docs/output_format.md does not document:

  check_output_format.py OUTPUT_FORMAT.md STUDY SUMMARY.json [SUMMARY.json ...]

Every top-level field, every run field, every `settings` field and every
metric name of the summaries must appear in the page: the settings in the
study's `### settings` table, the metrics in one of the study's `metrics`
tables or in "Metrics common to every study", the fallback keys in the
"Adaptive diagnostics columns" code table. A table cell lists one or more
names in backticks (`S`, `S_min`, `n_max`); a range `J1` .. `J8` stands for
every name from the first to the last number. The check reads the page, not
the code, so a field added to the code without its documentation fails it.
Exit status 0 when everything is documented, 1 with the undocumented names
listed otherwise."""
import json
import re
import sys

NAME = re.compile(r"`([A-Za-z_][A-Za-z0-9_]*)`")
RANGE = re.compile(r"`([A-Za-z_]+?)(\d+)`\s*\.\.\s*`([A-Za-z_]+?)(\d+)`")


def sections(text):
    """{heading: body} for every ## and ### heading (the ### bodies also stay in their ##)."""
    out = {}
    current2 = current3 = None
    for line in text.splitlines():
        if line.startswith("## "):
            current2, current3 = line[3:].strip(), None
            out[current2] = []
        elif line.startswith("### "):
            current3 = (current2, line[4:].strip())
            out[current3] = []
        if current2 is not None:
            out[current2].append(line)
        if current3 is not None:
            out[current3].append(line)
    return {k: "\n".join(v) for k, v in out.items()}


def first_cell_names(body):
    """Names in backticks in the first cell of every table row of body, ranges expanded."""
    names = set()
    for line in body.splitlines():
        if not line.startswith("|") or line.startswith("| ---"):
            continue
        cell = line.split("|")[1]
        for m in RANGE.finditer(cell):
            if m.group(1) == m.group(3):
                names.update("%s%d" % (m.group(1), i) for i in range(int(m.group(2)), int(m.group(4)) + 1))
        names.update(NAME.findall(cell))
    return names


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    doc_path, study, summaries = argv[1], argv[2], argv[3:]
    with open(doc_path) as f:
        sec = sections(f.read())
    key = "`%s`" % study
    if key not in sec:
        print("FAIL: docs/output_format.md has no section '## %s'" % key)
        return 1
    settings_doc = set()
    metrics_doc = set()
    for k, body in sec.items():
        if isinstance(k, tuple) and k[0] == key:
            if k[1].startswith("`settings`"):
                settings_doc |= first_cell_names(body)
            elif k[1].startswith("`metrics`"):
                metrics_doc |= first_cell_names(body)
    common = sec.get(("The JSON summary (`--json FILE`)", "Metrics common to every study"), "")
    metrics_doc |= first_cell_names(common)
    top_doc = first_cell_names(sec.get(("The JSON summary (`--json FILE`)", "Top level"), ""))
    run_doc = first_cell_names(sec.get(("The JSON summary (`--json FILE`)", "Run object"), ""))
    reasons_doc = set()
    diag = sec.get("Adaptive diagnostics columns (every study's time series)", "")
    for line in diag.splitlines():
        cells = line.split("|")
        if len(cells) > 3 and cells[1].strip().isdigit():
            reasons_doc |= set(NAME.findall(cells[2]))
    reasons_doc.add("any")

    missing = {"top level": set(), "run": set(), "settings": set(), "metrics": set(), "fallback_rates": set()}
    runs = 0
    for path in summaries:
        with open(path) as f:
            j = json.load(f)
        if j.get("plant") != study:
            print("FAIL: %s is the summary of '%s', not '%s'" % (path, j.get("plant"), study))
            return 1
        missing["top level"] |= set(j) - top_doc
        missing["settings"] |= set(j.get("settings", {})) - settings_doc
        for r in j.get("runs", []):
            runs += 1
            missing["run"] |= set(r) - run_doc
            missing["metrics"] |= set(r.get("metrics", {})) - metrics_doc
            missing["fallback_rates"] |= set(r.get("fallback_rates", {})) - reasons_doc
    fails = 0
    for what, names in missing.items():
        if names:
            fails += len(names)
            print("FAIL: %s: %s written but not documented in docs/output_format.md" % (what, ", ".join(sorted(names))))
    print("check_output_format: %s, %d summaries, %d runs, %d settings / %d metrics documented, %d undocumented names"
          % (study, len(summaries), runs, len(settings_doc), len(metrics_doc), fails))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
