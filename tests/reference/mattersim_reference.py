"""An independent statement of MatterSim's discretized agent and of the writers that run it.

Written from the facts in docs/conventions.md, for comparison with navforge: it shares no code
with navforge's C++ (nor with the peers' code, which is not in this repository). Rendering is
off, as every tool that writes pre-training or fine-tuning data runs the simulator.

- `Simulator`: MatterSim with setDiscretizedViewingAngles(true): newEpisode, makeAction, the
  state (viewIndex, heading, elevation, navigableLocations, sorted by angular distance).
- `prevalent_trajectory`: the Speaker-Follower panoramic environment that wrote PREVALENT's data:
  at each step a sweep of the 36 views from the agent's heading (looking down first) collects
  every neighbour with the view in which it is nearest the centre; the candidates are STOP then
  those neighbours sorted by |relative heading| (a stable sort of the sweep's first-seen order);
  the teacher turns one 30-degree step at a time until it faces the chosen neighbour's view, then
  moves to it (moving keeps the heading).
- `candidate_views`: EnvDrop's / HAMT's sweep from (heading 0, elevation -30 deg), the
  scanvp_candview_relangles.json entries [view, angular distance, rel_heading, rel_elevation].
- `hamt_record`: HAMT's pre-training jsonl fields as HAMT's own loader (MultiStepNavData) reads
  them: path_viewindex, action_viewindex, abs_pos_angles and rel_act_angles, the last being the
  angle HAMT computes for the teacher's candidate: the candidate view's offset from the agent's
  view (heading relative, elevation absolute) plus the neighbour's angles in that view.
"""
import json
import math
import os

HEADINGS = 12
STEP = math.pi * 2.0 / HEADINGS       # MatterSim's heading increment
ELEVATION_STEP = math.pi / 6.0        # and elevation increment


class Location:
    def __init__(self, viewpoint_id, ix, pos, rel_heading=0.0, rel_elevation=0.0, rel_distance=0.0):
        self.viewpointId = viewpoint_id
        self.ix = ix
        self.x, self.y, self.z = pos
        self.rel_heading = rel_heading
        self.rel_elevation = rel_elevation
        self.rel_distance = rel_distance


class Graph:
    """One connectivity file: positions and, per included viewpoint, its navigable neighbours."""

    def __init__(self, path):
        with open(path) as f:
            data = json.load(f)
        self.ids = [v["image_id"] for v in data]
        self.index = {vp: i for i, vp in enumerate(self.ids)}
        self.pos = [(v["pose"][3], v["pose"][7], v["pose"][11]) for v in data]
        self.included = [bool(v["included"]) for v in data]
        self.adjacent = [[j for j, u in enumerate(v["unobstructed"]) if u and data[j]["included"]] for v in data]


class State:
    pass


class Simulator:
    def __init__(self, connectivity_dir, width=640, height=480, vfov=math.radians(60)):
        self.dir = connectivity_dir
        self.width, self.height, self.vfov = width, height, vfov
        self.graphs = {}
        self.state = State()

    def graph(self, scan):
        if scan not in self.graphs:
            self.graphs[scan] = Graph(os.path.join(self.dir, f"{scan}_connectivity.json"))
        return self.graphs[scan]

    def _set_heading_elevation(self, heading, elevation):
        s = self.state
        h = math.fmod(heading, 2 * math.pi)
        while h < 0:
            h += 2 * math.pi
        q = h / STEP
        step = math.floor(q)
        step += 1 if q - step >= 0.5 else 0  # lround of a non-negative value
        if step == HEADINGS:
            step = 0
        s.heading = step * STEP
        if elevation < -ELEVATION_STEP / 2:
            s.elevation, level = -ELEVATION_STEP, 0
        elif elevation > ELEVATION_STEP / 2:
            s.elevation, level = ELEVATION_STEP, 2
        else:
            s.elevation, level = 0.0, 1
        s.viewIndex = step + HEADINGS * level

    def _populate(self):
        s = self.state
        g = self.graph(s.scanId)
        here = s.location.ix
        px, py, pz = g.pos[here]
        cam_x, cam_y = math.sin(s.heading), math.cos(s.heading)  # heading from +y, right positive
        cos_half = math.cos(self.vfov * self.width / self.height / 2.0)
        locs = [s.location]
        for j in g.adjacent[here]:
            qx, qy, qz = g.pos[j]
            dx, dy, dz = qx - px, qy - py, qz - pz
            horiz = math.hypot(dx, dy)
            rel_elevation = math.atan2(dz, horiz) - s.elevation
            tx, ty = (dx / horiz, dy / horiz) if horiz > 0 else (0.0, 0.0)
            if tx * cam_x + ty * cam_y >= cos_half:
                rel_heading = math.atan2(dx * cam_y - dy * cam_x, dx * cam_x + dy * cam_y)
                locs.append(Location(g.ids[j], j, g.pos[j], rel_heading, rel_elevation, math.sqrt(dx * dx + dy * dy + dz * dz)))
        locs.sort(key=lambda l: math.sqrt(l.rel_heading ** 2 + l.rel_elevation ** 2))
        s.navigableLocations = locs

    def newEpisode(self, scan, viewpoint, heading, elevation):
        g = self.graph(scan)
        self.state.scanId = scan
        self.state.step = 0
        self._set_heading_elevation(heading, elevation)
        ix = g.index[viewpoint]
        self.state.location = Location(viewpoint, ix, g.pos[ix])
        self._populate()

    def makeAction(self, index, heading, elevation):
        s = self.state
        if index < 0 or index >= len(s.navigableLocations):
            raise ValueError(f"MatterSim: Invalid action index: {index}")
        loc = s.navigableLocations[index]
        s.location = Location(loc.viewpointId, loc.ix, (loc.x, loc.y, loc.z))
        s.step += 1
        h = STEP if heading > 0 else -STEP if heading < 0 else 0.0
        e = ELEVATION_STEP if elevation > 0 else -ELEVATION_STEP if elevation < 0 else 0.0
        self._set_heading_elevation(s.heading + h, s.elevation + e)
        self._populate()

    def getState(self):
        return self.state


def _angular(loc):
    return math.sqrt(loc.rel_heading ** 2 + loc.rel_elevation ** 2)


def _canonical(x):
    return x - 2 * math.pi * round(x / (2 * math.pi))


def _turn(sim, heading_steps, elevation_steps):
    heading_steps = (heading_steps + 6) % 12 - 6  # the shorter way round
    for _ in range(abs(heading_steps)):
        sim.makeAction(0, math.copysign(1, heading_steps), 0)
    for _ in range(abs(elevation_steps)):
        sim.makeAction(0, 0, math.copysign(1, elevation_steps))


def panorama_candidates(sim):
    """STOP, then the sweep's neighbours sorted by |rel_heading|; the agent ends where it began."""
    start_view = sim.getState().viewIndex
    _turn(sim, 0, -(start_view // 12))
    seen = {}
    for r in range(36):
        base_heading = (r % 12) * STEP
        base_elevation = (r // 12 - 1) * ELEVATION_STEP
        s = sim.getState()
        for loc in s.navigableLocations[1:]:
            d = _angular(loc)
            if loc.viewpointId not in seen or d < seen[loc.viewpointId]["distance"]:
                entry = seen.setdefault(loc.viewpointId, {})
                entry.update(viewpoint=loc.viewpointId, view=s.viewIndex, distance=d,
                             rel_heading=_canonical(base_heading + loc.rel_heading),
                             rel_elevation=base_elevation + loc.rel_elevation)
        sim.makeAction(0, 1, 1 if (r + 1) % 12 == 0 else 0)
    _turn(sim, 0, -2 + start_view // 12)
    assert sim.getState().viewIndex == start_view
    return [None] + sorted(seen.values(), key=lambda c: abs(c["rel_heading"]))


def prevalent_trajectory(sim, scan, path, heading):
    """Per step: (viewIndex, heading, elevation, candidates, teacher action, its embedding)."""
    sim.newEpisode(scan, path[0], heading, 0.0)
    steps = []
    for t, vp in enumerate(path):
        s = sim.getState()
        assert s.location.viewpointId == vp
        cands = panorama_candidates(sim)
        view, h, e = s.viewIndex, s.heading, s.elevation
        if t + 1 == len(path):
            steps.append(dict(view=view, heading=h, elevation=e, candidates=cands[1:], action=0, emd=(-1, 90, 90)))
            break
        action = next(k for k in range(1, len(cands)) if cands[k]["viewpoint"] == path[t + 1])
        c = cands[action]
        steps.append(dict(view=view, heading=h, elevation=e, candidates=cands[1:], action=action,
                          emd=(c["view"], c["rel_heading"], c["rel_elevation"])))
        # the teacher turns to the candidate's view, then takes the navigable location
        _turn(sim, c["view"] % 12 - view % 12, c["view"] // 12 - view // 12)
        s = sim.getState()
        assert s.viewIndex == c["view"]
        sim.makeAction(next(k for k, l in enumerate(s.navigableLocations) if l.viewpointId == path[t + 1]), 0, 0)
    return steps


def candidate_views(sim, scan, viewpoint):
    """{neighbour: [view, angular distance, rel_heading, rel_elevation]} swept from view 0."""
    best = {}
    for ix in range(36):
        if ix == 0:
            sim.newEpisode(scan, viewpoint, 0.0, math.radians(-30))
        else:
            sim.makeAction(0, 1.0, 1.0 if ix % 12 == 0 else 0.0)
        s = sim.getState()
        assert s.viewIndex == ix
        for loc in s.navigableLocations[1:]:
            d = _angular(loc)
            if loc.viewpointId not in best or d < best[loc.viewpointId][1]:
                best[loc.viewpointId] = [ix, d, loc.rel_heading, loc.rel_elevation]
    return best


def hamt_record(sim, scan, path, heading, cand_cache):
    """HAMT's jsonl trajectory fields, and the value its loader computes for each teacher action."""
    def cands(vp):
        if (scan, vp) not in cand_cache:
            cand_cache[(scan, vp)] = candidate_views(sim, scan, vp)
        return cand_cache[(scan, vp)]

    sim.newEpisode(scan, path[0], heading, 0.0)
    path_view = [sim.getState().viewIndex]
    for a, b in zip(path[:-1], path[1:]):
        path_view.append(cands(a)[b][0])
    action_view = path_view[1:] + [-1]
    abs_pos = [[(i % 12) * math.radians(30), (i // 12 - 1) * math.radians(30)] for i in path_view]
    rel_act = []
    for t in range(len(path) - 1):
        v = cands(path[t])[path[t + 1]]
        rel_act.append([(v[0] % 12) * math.radians(30) - (path_view[t] % 12) * math.radians(30) + v[2],
                        (v[0] // 12 - 1) * math.radians(30) + v[3]])
    return dict(path_viewindex=path_view, action_viewindex=action_view, abs_pos_angles=abs_pos, rel_act_angles=rel_act)
