"""An independent statement of R2R's navigation metrics, for comparison with eval-nav.

From their definitions (docs/navigation.md): R2R's evaluation script (Anderson et al. 2018) for
TL, NE, SR, OSR and SPL with an error margin of 3 m; nDTW and SDTW (Ilharco et al. 2019) and
CLS (Jain et al. 2019) with a 3 m threshold. Distances are geodesic on the navigation graph
(networkx Dijkstra). Shares no code with navforge.
"""
import json
import math
import os

import networkx as nx

MARGIN = 3.0


def load_graph(conn_dir, scan):
    with open(os.path.join(conn_dir, f"{scan}_connectivity.json")) as f:
        data = json.load(f)
    g = nx.Graph()
    for i, a in enumerate(data):
        if not a["included"]:
            continue
        g.add_node(a["image_id"])
        for j, b in enumerate(data):
            if j > i and b["included"] and a["unobstructed"][j]:
                pa, pb = (a["pose"][3], a["pose"][7], a["pose"][11]), (b["pose"][3], b["pose"][7], b["pose"][11])
                g.add_edge(a["image_id"], b["image_id"], weight=math.dist(pa, pb))
    return g


def distances(g):
    return dict(nx.all_pairs_dijkstra_path_length(g))


def dtw(d, pred, ref):
    inf = float("inf")
    table = [[inf] * (len(ref) + 1) for _ in range(len(pred) + 1)]
    table[0][0] = 0.0
    for i in range(1, len(pred) + 1):
        for j in range(1, len(ref) + 1):
            table[i][j] = d[pred[i - 1]][ref[j - 1]] + min(table[i - 1][j], table[i][j - 1], table[i - 1][j - 1])
    return table[len(pred)][len(ref)]


def length(d, path):
    return sum(d[a][b] for a, b in zip(path[:-1], path[1:]))


def score(d, trajectory, reference):
    """trajectory: the agent's viewpoints (repeats allowed); reference: the gold path."""
    start, goal = reference[0], reference[-1]
    tl = length(d, trajectory)
    ne = d[trajectory[-1]][goal]
    shortest = d[start][goal]
    sr = float(ne < MARGIN)
    osr = float(min(d[v][goal] for v in trajectory) < MARGIN)
    spl = sr * shortest / max(tl, shortest)
    pred = [v for k, v in enumerate(trajectory) if k == 0 or trajectory[k - 1] != v]
    ndtw = math.exp(-dtw(d, pred, reference) / (len(reference) * MARGIN))
    pc = sum(math.exp(-min(d[r][p] for p in pred) / MARGIN) for r in reference) / len(reference)
    epl = pc * length(d, reference)
    pl = length(d, pred)
    ls = epl / (epl + abs(epl - pl)) if epl + abs(epl - pl) > 0 else 1.0
    return {"TL": tl, "NE": ne, "SR": sr, "OSR": osr, "SPL": spl, "nDTW": ndtw, "SDTW": sr * ndtw, "CLS": pc * ls,
            "steps": len(trajectory) - 1, "shortest": shortest}
