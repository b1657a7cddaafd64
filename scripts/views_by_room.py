#!/usr/bin/env python3
"""Picks one viewpoint of each named room type in make-houses houses, for featurize --dump-views.

    views_by_room.py HOUSES CONNECTIVITY SCANS_FILE TYPE [TYPE ...]

Prints 'SCAN:VIEWPOINT TYPE' a line, in the order asked. TYPE is a room type of the house JSON
(navforge.house v2: 'bedroom', 'living room', ...) or 'stairs': a viewpoint on a flight (inside a
stair's box, its floor point between two storeys). A viewpoint's room: the room of its storey
(floor point z over the storey height ceiling + slab) whose polygon holds its x, y. The first
viewpoint that matches is taken, in the scans file's order and then the connectivity file's; a
type that no house has is an error.
"""
import functools
import json
import os
import sys


def inside(polygon, x, y):
    hit = False
    for (x0, y0), (x1, y1) in zip(polygon, polygon[1:] + polygon[:1]):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            hit = not hit
    return hit


def main(argv):
    if len(argv) < 5:
        sys.exit(__doc__)
    houses, connectivity, scans_file, types = argv[1], argv[2], argv[3], argv[4:]
    scans = open(scans_file).read().split()
    for wanted in types:
        found = next((f"{scan}:{vp}" for scan in scans for vp in matches(houses, connectivity, scan, wanted)), None)
        if not found:
            sys.exit(f"views_by_room: no house of {scans_file} has an included viewpoint in a room of type '{wanted}'")
        print(found, wanted)


@functools.lru_cache(maxsize=None)
def load(houses, connectivity, scan):
    """A scan's house file and connectivity, read once for every type asked."""
    return (json.load(open(os.path.join(houses, scan, scan + "_house.json"))),
            json.load(open(os.path.join(connectivity, scan + "_connectivity.json"))))


def matches(houses, connectivity, scan, wanted):
    """The viewpoints of scan in a room of type wanted (or on a flight), in the file's order."""
    house, viewpoints = load(houses, connectivity, scan)
    storey = house["ceiling"] + house["slab"]
    for v in viewpoints:
        if not v["included"]:
            continue
        x, y, z = v["pose"][3], v["pose"][7], v["pose"][11] - v["height"]
        level = z / storey
        if wanted == "stairs":
            if abs(level - round(level)) > 0.05 and any(
                    s["box"][0] <= x <= s["box"][1] and s["box"][2] <= y <= s["box"][3] for s in house["stairs"]):
                yield v["image_id"]
        elif abs(level - round(level)) <= 0.05 and any(
                r["type"] == wanted and r["floor"] == round(level) and inside(r["polygon"], x, y) for r in house["rooms"]):
            yield v["image_id"]


if __name__ == "__main__":
    main(sys.argv)
