#!/usr/bin/python3
"""Statistics of template instructions on the synthetic world (docs/mesh.md, "Template instructions"):
vocabulary, length, and how many a blind agent could follow from their turn words alone.

    benchmarks/instruction_stats.py --instructions R2R.json --connectivity GRAPHS --houses HOUSES

"Turn-only solvable": the instruction's turn words, in order ("left", "right", "around" or "turn
back", "up" or "down" the stairs; "straight" is the default and not counted), equal the turn skeleton of every path from the
same start whose goal lies within 3 m of the instruction's goal, and of no other. A path's turn
skeleton is what the template generator says of it, restated here from docs/mesh.md without its
code: the turn at the start, then the turn taken on entering each next room (at the step that
leaves the previous one) and the direction of each flight of stairs; candidate paths are the
shortest paths (by distance) from the start to every viewpoint 2 to 8 hops away. An agent that
hears only the turn words and knows every path's skeleton reaches the goal exactly when the
instruction is turn-only solvable, so that fraction is what eyes cannot add to.
"""
import argparse
import heapq
import json
import math
import os
import re
from collections import Counter

TURN_WORDS = {"left": "L", "right": "R", "around": "A", "climb": "U", "descend": "D", "upstairs": "U", "downstairs": "D"}
STAIRS = {"stairs", "staircase", "steps", "stairwell"}


def words(text):
    return re.findall(r"[a-z]+", text.lower())


def instruction_skeleton(text):
    """Turn words in order; "up" and "down" count next to the stairs ("up the staircase", "take
    the staircase down"), not in "down the hallway"; "left" and "right" after "on your", "to the"
    and the like say which side a landmark is on, and do not count."""
    w = words(text)
    out = []
    for i, x in enumerate(w):
        if x in ("left", "right") and i >= 2 and w[i - 1] in ("your", "the") and w[i - 2] in ("on", "to"):
            continue  # which side a landmark is passed on ("on your left", "to the right"), not a turn
        if x in TURN_WORDS:
            out.append(TURN_WORDS[x])
        elif x == "back" and i > 0 and w[i - 1] in ("turn", "head"):
            out.append("A")
        elif x in ("up", "down") and (STAIRS & set(w[i + 1:i + 3]) or STAIRS & set(w[max(0, i - 1):i])):
            out.append("U" if x == "up" else "D")
    return tuple(out)


class House:
    def __init__(self, path):
        h = json.load(open(path))
        self.storey = h["ceiling"] + h["slab"]
        self.floors = h["floors"]
        self.rooms = [(r["type"], r["floor"], r["polygon"][0][0], r["polygon"][2][0], r["polygon"][0][1], r["polygon"][2][1])
                      for r in h["rooms"]]

    def room_at(self, x, y, z):
        f = min(max(int(math.floor((z + 0.5) / self.storey)), 0), self.floors - 1)
        for i, (_, floor, x0, x1, y0, y1) in enumerate(self.rooms):
            if floor == f and x0 <= x <= x1 and y0 <= y <= y1:
                return i
        return -1


def turn_class(rel):
    deg = math.degrees(rel)
    if abs(deg) < 25:
        return "S"
    if abs(deg) > 135:
        return "A"
    return "R" if deg > 0 else "L"


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def path_skeleton(house, pos, heights, walk, heading):
    """The turn skeleton the template generator gives a walk (graph indices) starting at `heading`."""
    hops = []  # (relative heading of each hop) with the agent turning to face each next viewpoint
    h = heading
    for a, b in zip(walk, walk[1:]):
        dx, dy = pos[b][0] - pos[a][0], pos[b][1] - pos[a][1]
        target = math.atan2(dx, dy)  # MatterSim: heading 0 along +y, clockwise
        hops.append(wrap(target - h))
        h = target
    rooms = []
    for i, v in enumerate(walk):
        r = house.room_at(pos[v][0], pos[v][1], pos[v][2] - heights[v])
        if r < 0:
            continue
        stair = house.rooms[r][0] == "staircase"
        if rooms and rooms[-1][0] == r:
            rooms[-1][2] = i
        elif rooms and stair and house.rooms[rooms[-1][0]][0] == "staircase" and house.rooms[r][1] != house.rooms[rooms[-1][0]][1]:
            up = house.rooms[r][1] > house.rooms[rooms[-1][0]][1]
            rooms[-1] = [r, rooms[-1][1], i, "U" if up else "D"]
        else:
            rooms.append([r, i, i, None])
    out = []
    first = turn_class(hops[0]) if hops else "S"
    if first != "S":
        out.append(first)
    if rooms and rooms[0][3]:
        out.append(rooms[0][3])
    for k in range(1, len(rooms)):
        t = turn_class(hops[rooms[k - 1][2]]) if rooms[k - 1][2] < len(hops) else "S"
        if t != "S":
            out.append(t)
        if rooms[k][3]:
            out.append(rooms[k][3])
    return tuple(out)


def shortest_paths(adj, pos, start, max_hops=8):
    """Dijkstra by distance from start; each viewpoint's path (list of indices) up to max_hops."""
    dist, prev = {start: 0.0}, {start: None}
    todo = [(0.0, start)]
    while todo:
        d, u = heapq.heappop(todo)
        if d > dist[u]:
            continue
        for w in adj[u]:
            nd = d + math.dist(pos[u], pos[w])
            if nd < dist.get(w, 1e18):
                dist[w], prev[w] = nd, u
                heapq.heappush(todo, (nd, w))
    paths = {}
    for v in dist:
        p, u = [], v
        while u is not None:
            p.append(u)
            u = prev[u]
        p.reverse()
        if 3 <= len(p) <= max_hops + 1:
            paths[v] = p
    return paths


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--instructions", required=True)
    ap.add_argument("--connectivity", required=True)
    ap.add_argument("--houses", required=True)
    ap.add_argument("--radius", type=float, default=3.0)
    a = ap.parse_args()
    data = json.load(open(a.instructions))
    vocab, lengths = Counter(), []
    graphs, houses, cache = {}, {}, {}
    solvable = total = 0
    for item in data:
        scan = item["scan"]
        if scan not in graphs:
            c = json.load(open(os.path.join(a.connectivity, f"{scan}_connectivity.json")))
            ids = {v["image_id"]: i for i, v in enumerate(c)}
            pos = [(v["pose"][3], v["pose"][7], v["pose"][11]) for v in c]
            heights = [v["height"] for v in c]
            adj = [[j for j, u in enumerate(v["unobstructed"]) if u] for v in c]
            graphs[scan] = (ids, pos, heights, adj)
            houses[scan] = House(os.path.join(a.houses, scan, f"{scan}_house.json"))
        ids, pos, heights, adj = graphs[scan]
        house = houses[scan]
        walk = [ids[v] for v in item["path"]]
        key = (scan, walk[0], item["heading"])
        if key not in cache:
            sk = {}
            for v, p in shortest_paths(adj, pos, walk[0]).items():
                sk.setdefault(path_skeleton(house, pos, heights, p, item["heading"]), []).append(v)
            cache[key] = sk
        goal = pos[walk[-1]]
        for text in item["instructions"]:
            w = words(text)
            vocab.update(w)
            lengths.append(len(w))
            total += 1
            matches = cache[key].get(instruction_skeleton(text), [])
            solvable += bool(matches) and all(math.dist(pos[v][:2], goal[:2]) <= a.radius and abs(pos[v][2] - goal[2]) < 1
                                              for v in matches)
    print(f"instructions\t{total}")
    print(f"vocabulary\t{len(vocab)}")
    print(f"mean words\t{sum(lengths) / max(1, len(lengths)):.1f}")
    print(f"turn-only solvable\t{solvable / max(1, total):.3f}\t({solvable} of {total})")


if __name__ == "__main__":
    main()
