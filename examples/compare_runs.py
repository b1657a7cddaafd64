#!/usr/bin/env python3
"""Compares two output folders of the same pipeline run twice (make demo): every file but the logs
(which carry times and rates) must have the same bytes. Prints what differs; exit 1 if anything does.

    compare_runs.py demo-out-1 demo-out-2
"""
import hashlib
import os
import sys

# Logs: times and throughput, by design not reproducible; the report shows the stage timings.
LOGS = ("train_log.tsv",)
LOG_SUFFIXES = (".txt",)
LOG_FOLDERS = ("report",)


def digests(root):
    out = {}
    for d, _, files in os.walk(root):
        if os.path.relpath(d, root).split(os.sep)[0] in LOG_FOLDERS:
            continue
        for f in files:
            if f in LOGS or f.endswith(LOG_SUFFIXES):
                continue
            p = os.path.join(d, f)
            h = hashlib.sha256()
            with open(p, "rb") as fh:
                for chunk in iter(lambda: fh.read(1 << 20), b""):
                    h.update(chunk)
            out[os.path.relpath(p, root)] = h.hexdigest()
    return out


def main():
    a, b = sys.argv[1], sys.argv[2]
    da, db = digests(a), digests(b)
    bad = sorted(set(da) ^ set(db)) + sorted(k for k in set(da) & set(db) if da[k] != db[k])
    for k in bad:
        print(f"differs: {k}")
    print(f"compare_runs: {len(da)} files, {len(bad)} differ ({a} vs {b})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
