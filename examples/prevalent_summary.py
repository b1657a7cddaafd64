#!/usr/bin/env python3
"""The summary of examples/prevalent.mk's run: its counts beside PREVALENT's (Hao et al., CVPR 2020)
and each stage's time (OUT/timings.tsv; a stage cut by a kill and rerun has two lines, summed).

    prevalent_summary.py OUT > OUT/summary.md
"""
import collections
import glob
import json
import os
import sys

PAPER = {"paths": 178_000, "instructions": 1_020_000, "triplets": 6_482_000}


def main():
    out = sys.argv[1]
    with open(os.path.join(out, "paths.json")) as f:
        paths = len(json.load(f))
    synthesized = 0
    for name in sorted(glob.glob(os.path.join(out, "synth", "synth.*.json"))):
        with open(name) as f:
            synthesized += sum(len(r["instructions"]) for r in json.load(f))
    with open(os.path.join(out, "triplets", "manifest.json")) as f:
        triplets = json.load(f)
    with open(os.path.join(out, "pretrain", "manifest.json")) as f:
        shards = json.load(f)
    human = triplets["provenance"]["arguments"]["instructions"][0]
    with open(human) as f:
        human_instructions = sum(len(r["instructions"]) for r in json.load(f))

    print("# PREVALENT's corpus at its scale (examples/prevalent.mk)\n")
    print("| | this run | PREVALENT |")
    print("| --- | --- | --- |")
    print(f"| sampled paths (61 R2R train scans) | {paths:,} | {PAPER['paths']:,} |")
    print(f"| synthesized instructions (drawn) | {synthesized:,} | {PAPER['instructions']:,} |")
    print(f"| instructions in the triplets (R2R train's {human_instructions:,} + unique synthesized) | "
          f"{triplets['extra']['instructions']:,} | – |")
    print(f"| triplets (image-text-action, one per step) | {triplets['total_records']:,} | {PAPER['triplets']:,} |")
    print(f"| pre-training records / shards | {shards['total_records']:,} / {len(shards['shards'])} | – |")
    print(f"| feature store | {triplets['extra']['feature_store']} ({triplets['extra']['feature_keys']:,} "
          "viewpoints) | ResNet-152 (ImageNet), 36 views |")

    times = collections.OrderedDict()
    timings = os.path.join(out, "timings.tsv")
    if os.path.exists(timings):
        with open(timings) as f:
            for line in f:
                stage, seconds = line.rstrip("\n").split("\t")
                if stage.startswith("synth-instructions"):
                    stage = "synth-instructions (all shards)"
                times[stage] = times.get(stage, 0.0) + float(seconds)
    print("\n| stage | seconds |")
    print("| --- | --- |")
    for stage, seconds in times.items():
        print(f"| {stage} | {seconds:,.0f} |")
    print(f"| total | {sum(times.values()):,.0f} |")
    if "synth-instructions (all shards)" in times:
        print(f"\nSynthesis: {synthesized / times['synth-instructions (all shards)']:,.0f} instructions/s.")


if __name__ == "__main__":
    main()
