"""Where a SUMO walker walks, as geometry: the walkable area of a network and each walk's waypoints.

SUMO routes a walk over normal edges (``person.getEdges``); between two of them it crosses a junction's
walking areas and crossings. :class:`WalkGeometry` (read once per network with sumolib) turns a walk
into waypoints: along each edge's sidewalk towards the junction it shares with the next edge, through
that junction (straight across one walking area; over the crossings that join the walking area where
the walker arrives to the one where it leaves, found breadth-first), and finally the arrival point.
The walkable area is every pedestrian lane, crossing and walking area as a clearance field (thin walking
areas, e.g. a dead end's turn, get a strip along their outline).
"""

from __future__ import annotations

from collections import deque
from functools import lru_cache
from pathlib import Path

import numpy as np

from planner.road.drivable import DrivableMap, Lane

WALKABLE_RESOLUTION = 0.1
AREA_STRIP_M = 1.0
"""Width (m) of the walkable strip laid along each walking area's outline."""


def polyline_distance(shape: np.ndarray, xy: np.ndarray) -> float:
    """Distance (m) from a point to a polyline (a closed ring: repeat its first point)."""
    a, b = shape[:-1], shape[1:]
    if not len(a):
        return float(np.linalg.norm(shape[0] - xy))
    d = b - a
    t = np.clip(((xy - a) * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(a + t[:, None] * d - xy, axis=1).min())


def point_at(shape: np.ndarray, s: float) -> np.ndarray:
    """The point ``s`` m along a polyline (clamped to its ends)."""
    seg = np.diff(shape, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    s = min(max(s, 0.0), cum[-1])
    i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
    f = (s - cum[i]) / lengths[i] if lengths[i] > 0 else 0.0
    return shape[i] + f * seg[i]


class WalkGeometry:
    """A network's walkable area and junction layout (see the module doc)."""

    def __init__(self, net):
        lanes, polygons = [], []
        self.sidewalk: dict[str, np.ndarray] = {}  # normal edge -> its first pedestrian lane's shape
        self.ends: dict[str, tuple[str, str]] = {}  # normal edge -> (from node, to node)
        self.areas: dict[str, list[np.ndarray]] = {}  # node -> its walking areas' rings
        self.crossings: dict[str, list[np.ndarray]] = {}  # node -> its crossings' (2, 2) ends
        self.node_xy: dict[str, np.ndarray] = {n.getID(): np.asarray(n.getCoord()[:2], float) for n in net.getNodes()}
        for edge in net.getEdges(withInternal=True):
            function = edge.getFunction() or "normal"
            for lane in edge.getLanes():
                shape = np.asarray(lane.getShape(), dtype=float)[:, :2]
                if function == "walkingarea":
                    node = edge.getFromNode().getID()
                    ring = np.vstack([shape, shape[:1]])
                    self.areas.setdefault(node, []).append(ring)
                    if len(shape) >= 3:
                        polygons.append(shape)
                    for a, b in zip(ring[:-1], ring[1:]):
                        if np.linalg.norm(b - a) > 1e-3:
                            lanes.append(Lane(np.array([a, b]), AREA_STRIP_M, directed=False, lane_id=lane.getID()))
                elif lane.allows("pedestrian") and len(shape) >= 2 and function in ("normal", "crossing"):
                    lanes.append(Lane(shape, float(lane.getWidth()), directed=False, lane_id=lane.getID()))
                    if function == "crossing":
                        self.crossings.setdefault(edge.getFromNode().getID(), []).append(shape[[0, -1]])
                    elif edge.getID() not in self.sidewalk:
                        self.sidewalk[edge.getID()] = shape
                        self.ends[edge.getID()] = (edge.getFromNode().getID(), edge.getToNode().getID())
        self.walkable = DrivableMap.from_shapes(lanes, polygons, resolution=WALKABLE_RESOLUTION) if lanes else None
        self._legs: dict[tuple[str, str, str], list[np.ndarray]] = {}  # (edge, next edge, node) -> waypoints

    # ---------------------------------------------------------------------------------------------
    def _end_at(self, edge: str, node: str) -> np.ndarray:
        shape = self.sidewalk[edge]
        xy = self.node_xy[node]
        return shape[0] if np.linalg.norm(shape[0] - xy) <= np.linalg.norm(shape[-1] - xy) else shape[-1]

    def _area_of(self, node: str, xy: np.ndarray) -> int | None:
        rings = self.areas.get(node, [])
        if not rings:
            return None
        return int(np.argmin([polyline_distance(r, xy) for r in rings]))

    def through_junction(self, node: str, a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
        """Waypoints from ``a`` to ``b`` inside junction ``node``: none within one walking area, else the
        ends of the crossings joining a's walking area to b's (breadth-first; none found: none)."""
        wa, wb = self._area_of(node, a), self._area_of(node, b)
        if wa is None or wa == wb:
            return []
        rings = self.areas[node]
        links = []
        for ends in self.crossings.get(node, []):
            i, j = self._area_of(node, ends[0]), self._area_of(node, ends[1])
            links += [(i, j, ends[0], ends[1]), (j, i, ends[1], ends[0])]
        prev = {wa: None}
        queue = deque([wa])
        while queue:
            u = queue.popleft()
            for i, j, p, q in links:
                if i == u and j not in prev:
                    prev[j] = (u, p, q)
                    queue.append(j)
        if wb not in prev or len(rings) < 2:
            return []
        out, v = [], wb
        while prev[v] is not None:
            u, p, q = prev[v]
            out = [p, q] + out
            v = u
        return out

    def waypoints(self, edges: tuple[str, ...], start: np.ndarray, arrival_pos: float) -> list[np.ndarray]:
        """A walk's waypoints from ``start`` over normal ``edges`` to ``arrival_pos`` on the last one."""
        edges = tuple(e for e in edges if e in self.sidewalk)
        if not edges:
            return []
        out: list[np.ndarray] = []
        for e, nxt in zip(edges, edges[1:]):
            shared = set(self.ends[e]) & set(self.ends[nxt])
            if not shared:
                continue  # not adjacent: SUMO's route is odd here; aim straight on
            node = min(shared, key=lambda n: np.linalg.norm(self.node_xy[n] - (out[-1] if out else start)))
            leg = self._legs.get((e, nxt, node))
            if leg is None:  # a leg depends on its two edges and junction only: built once per network
                a, b = self._end_at(e, node), self._end_at(nxt, node)
                leg = self._legs[(e, nxt, node)] = [a, *self.through_junction(node, a, b), b]
            out += leg
        out.append(point_at(self.sidewalk[edges[-1]], arrival_pos))
        return out


@lru_cache(maxsize=8)
def _geometry_cached(net_file: str, _mtime: int) -> WalkGeometry:
    from sumo_crowd.worlds.sumo.build import read_net

    return WalkGeometry(read_net(net_file))


def walk_geometry(net_file) -> WalkGeometry:
    """The :class:`WalkGeometry` of a network file (cached per file and modification time)."""
    p = Path(net_file).resolve()
    return _geometry_cached(str(p), p.stat().st_mtime_ns)
