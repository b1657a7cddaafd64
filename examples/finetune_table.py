#!/usr/bin/env python3
"""The fine-tuning experiment's table: eval-nav metrics of each configuration over its seeds.

  finetune_table.py --title TITLE -o experiment.tsv  LABEL=run1.metrics.json,run2.metrics.json ...

Writes a TSV (a '# title' line, a header, one row per configuration: seeds, episodes, then the
mean and the sample standard deviation over the seeds of SR, SPL and nDTW, from each run's
'total') that `navforge report` renders, and prints the same table as Markdown.
"""
import argparse
import json
import math
import os
import sys

METRICS = ("SR", "SPL", "nDTW")


def mean_sd(xs):
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0
    return m, sd


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--title", required=True)
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("runs", nargs="+", help="LABEL=metrics.json[,metrics.json...]")
    a = ap.parse_args()
    rows = []
    for spec in a.runs:
        label, _, files = spec.partition("=")
        totals = []
        for f in files.split(","):
            with open(f) as fh:
                totals.append(json.load(fh)["total"])
        episodes = {t["episodes"] for t in totals}
        if len(episodes) != 1:
            sys.exit(f"finetune_table: {label}: the seeds scored different episode counts {sorted(episodes)}")
        row = [label, str(len(totals)), str(episodes.pop())]
        for k in METRICS:
            m, sd = mean_sd([t[k] for t in totals])
            row += ["%.4f" % m, "%.4f" % sd]
        rows.append(row)
    header = ["configuration", "seeds", "episodes"] + [x for k in METRICS for x in (k, k + "_sd")]
    tmp = a.output + ".tmp"
    with open(tmp, "w") as fh:
        fh.write("# " + a.title + "\n" + "\t".join(header) + "\n")
        for r in rows:
            fh.write("\t".join(r) + "\n")
    os.replace(tmp, a.output)
    print("| configuration | seeds | " + " | ".join(METRICS) + " |")
    print("|---|---|" + "---|" * len(METRICS))
    for r in rows:
        cells = ["%s ± %s" % (r[3 + 2 * i], r[4 + 2 * i]) for i in range(len(METRICS))]
        print("| " + r[0] + " | " + r[1] + " | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
