"""The search's settings: :class:`SearchConfig` (what every option of the MCTS planners sets; the search
itself is :mod:`planner.mcts.search`, which re-exports these names)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from planner.safety.braking import BrakingCheck
from planner.cost import SEFS, CostWeights
from planner.road.map_cost import MapWeights

DEFAULT_C = math.sqrt(2.0) / 2.0
TREE_NODES_MAX = 1_000_000
"""Hard ceiling of ``max_nodes``: a search tree never holds more nodes, whatever the budget."""
NODE_AGENT_ROWS_MAX = 750_000
"""A tree's nodes x observed agents at most (each such row holds the agent's prediction in the tree and,
for the response RNN, ~1 KB of hidden state in the predictor's pool): a crowded observation gets a
smaller tree (never below 1 + 8 k nodes), so memory stays bounded (~0.8 GB) whatever the crowd."""
ENGINES = ("numba", "numpy")
SEF2_ACCEL_WEIGHT_DEFAULT = 1.0
"""The paper's SEF2: U / gap * (1 + |a|)."""
SEF2_ACCEL_WEIGHT_MAX = 1000.0
"""The largest ``sef2_accel_weight`` (beyond it the goal term no longer matters near anyone)."""


PARTS: dict[str, tuple[str, ...]] = {
    "search": ("k", "c", "max_depth", "budget_ms", "iterations", "max_nodes", "normalise", "virtual_loss", "widen",
               "prior", "choose_share"),
    "engine": ("engine",),
    "reuse": ("reuse", "reuse_share", "reuse_charge"),
    "evaluation": ("sef", "weights", "goal_norm", "sef2_accel_weight"),
    "safety": ("ics", "ics_terminal", "braking", "ttc_weight"),
    "map": ("use_map", "map_weights"),
    "gap": ("gap_weight", "gap_s", "gap_reach"),
    "route": ("route_weight", "route_deadband", "junction_stop_weight", "junction_v_min"),
    "junction": ("junction_gap_weight", "junction_gap_s", "junction_decel", "junction_escape"),
}
"""The parts of :class:`SearchConfig`, each field in one: the tree search and its budget; the engine; tree
reuse; the state evaluation (SEF1/SEF2); the safety terms (braking test, time to collision); the drivable
map; and the named cost terms (:class:`planner.cost.NodeTerm`: gap, route, junction), each with its
weight. The fields stay flat (every planner option names one: ``k=10``, ``gap_weight=2``)."""


@dataclass(frozen=True)
class SearchConfig:
    """The MCTS search's settings, in the parts of :data:`PARTS` (:meth:`part` gives one as a dict)."""

    k: int = 40
    """Nodes selected and expanded per iteration (one batched predictor call)."""
    c: float = DEFAULT_C
    max_depth: int = 20
    budget_ms: float | None = 300.0
    """Wall-clock budget per decision (including encoding); ignored when ``iterations`` is set."""
    iterations: int | None = None
    """Fixed number of iterations (deterministic given the seed)."""
    max_nodes: int = 60_000
    """Tree capacity, under a wall-clock budget and a fixed ``iterations`` budget alike: the tree of
    ``iterations`` holds min(1 + k * iterations, max_nodes) nodes and the search stops early when it is
    full, so no budget can exhaust memory (at most ``TREE_NODES_MAX``)."""
    sef: str = "sef1"
    weights: CostWeights = field(default_factory=CostWeights)
    sef2_accel_weight: float = SEF2_ACCEL_WEIGHT_DEFAULT
    """SEF2's weight w on each agent's predicted acceleration: its social term is U / gap * (1 + w |a|)
    (planner/cost.py); 1: the paper's SEF2, 0: SEF1's term. SEF1 ignores it."""
    normalise: bool = True
    """Min-max normalise the children's mean values per parent in V (sharpens small differences)."""
    virtual_loss: bool = True
    """Temporary visits also dilute w/n (a virtual reward of 0); False: only the exploration term."""
    widen: tuple[float, float] | None = (1.0, 0.5)
    """Progressive widening (a, b): a node with n visits gets at most ceil(a * n^b) children; None: plain UCT."""
    goal_norm: bool = True
    """Divide the goal weight by max(2 |R0 - G|, 1) so the goal term is ~1 per metre of progress."""
    prior: bool = True
    """Expand a node's untried actions goal-directed first (:mod:`planner.mcts.prior`); False: at random
    (the paper)."""
    ics: bool = True
    """Scale down the reward of nodes from which the robot cannot brake without driving into a predicted
    agent (:mod:`planner.safety.braking`, agents continued at their predicted velocity): by ``UNSAFE_SCALE``
    and by how deep the violation is."""
    ics_terminal: bool = False
    """Also stop expanding such nodes (False: their subtrees may still find a way out by steering)."""
    braking: BrakingCheck | None = None
    """The braking test's margins (None: defaults, with the action set's strongest deceleration)."""
    choose_share: float | None = 0.2
    """How a decision picks the root's child: None, the most visited (UCT, the paper); a share, the best
    mean value among children with at least that share of the most visited one's visits
    (:meth:`Tree.best_child`)."""
    ttc_weight: float = 2.0
    """With ``ics``: add ``ttc_weight * (1 - ttc / horizon)`` to a node's cost, ttc the time to collision
    driving on at its speed and heading (:meth:`BrakingCheck.time_to_collision`); in the goal term's units
    (about metres of progress with ``goal_norm``). 0: off."""

    reuse: bool = False
    """Keep the subtree under the action taken for the next decision (:mod:`planner.mcts.reuse`: its
    structure is replayed under the new observation, predictions and rewards redone)."""
    reuse_share: float = 0.5
    """With ``reuse``: at most this share of the decision's node budget is inherited."""
    reuse_charge: str = "nodes"
    """With ``reuse`` and a fixed ``iterations`` budget, what the replay costs in iterations: "nodes",
    ceil(nodes / K) (as many predicted nodes as a fresh search, more predictor calls); "calls", the larger
    of that and its predictor calls (no more calls, fewer nodes: it lost, docs/search_speed.md)."""
    engine: str = "numba"
    """How the tree's work runs: "numba" (compiled kernels, :mod:`planner.mcts.engine`) or "numpy" (the
    vectorised reference). Both grow the same tree for the same seed."""
    use_map: bool = True
    """Use the observation's drivable map (planner/road/map_cost.py) when it has one; False: the paper's cost."""
    map_weights: MapWeights = field(default_factory=MapWeights)
    gap_weight: float = 0.0
    """Gap acceptance (:mod:`planner.road.gap_cost`): cost of a node whose robot is within ``gap_reach`` of a
    crossing vehicle's predicted position up to ``gap_s`` before or after the node's time; 0: off."""
    gap_s: float = 1.5
    gap_reach: float = 3.5
    route_weight: float = 0.0
    """With a directed map (and ``use_map``): cost per metre the robot is further than ``route_deadband``
    from the centre line of its lanes to the goal (:mod:`planner.road.route_cost`); 0: off."""
    route_deadband: float = 0.5
    junction_stop_weight: float = 0.0
    """With a directed map: cost of a node standing or creeping (below ``junction_v_min``) on the junction
    lane of its route (:mod:`planner.road.route_cost`, "keeping the junction clear"); 0: off."""
    junction_v_min: float = 3.0
    junction_gap_weight: float = 0.0
    """With a directed map: cost per metre a node could no longer stop before its route's junction while a
    crossing vehicle's predicted window blocks its way through (:mod:`planner.road.junction_gap`); 0: off."""
    junction_gap_s: float = 0.5
    junction_decel: float = 3.0
    junction_escape: bool = False
    """With a directed map: a node in its route's junction that may drive through it clear of every
    crossing vehicle's window is spared the braking test (:meth:`planner.road.junction_gap.JunctionGap.escapes`)."""

    def part(self, name: str) -> dict:
        """The settings of one part of :data:`PARTS` (e.g. ``"gap"``: its weight, gap time and reach)."""
        return {f: vars(self)[f] for f in PARTS[name]}

    def __post_init__(self):
        if self.reuse_charge not in ("calls", "nodes"):
            raise ValueError(f"reuse_charge must be 'calls' or 'nodes', got {self.reuse_charge!r}")
        if not 0.0 < self.reuse_share <= 1.0:
            raise ValueError(f"reuse_share must be in (0, 1], got {self.reuse_share}")
        if self.gap_weight < 0 or self.gap_s < 0 or self.gap_reach <= 0:
            raise ValueError("gap_weight and gap_s must be >= 0 and gap_reach > 0")
        if self.route_weight < 0 or self.route_deadband < 0 or self.junction_stop_weight < 0:
            raise ValueError("route_weight, route_deadband and junction_stop_weight must be >= 0")
        if self.junction_gap_weight < 0 or self.junction_gap_s < 0 or not self.junction_decel > 0:
            raise ValueError("junction_gap_weight and junction_gap_s must be >= 0 and junction_decel > 0")
        if not self.junction_v_min > 0:
            raise ValueError(f"junction_v_min must be > 0, got {self.junction_v_min}")
        if self.engine not in ENGINES:
            raise ValueError(f"unknown engine {self.engine!r}; valid: {', '.join(ENGINES)}")
        if self.sef not in SEFS:
            raise ValueError(f"unknown sef {self.sef!r}; valid: {', '.join(SEFS)}")
        if not 0.0 <= self.sef2_accel_weight <= SEF2_ACCEL_WEIGHT_MAX:
            raise ValueError(f"sef2_accel_weight must be in [0, {SEF2_ACCEL_WEIGHT_MAX:g}], got {self.sef2_accel_weight}")
        if self.k < 1:
            raise ValueError(f"k must be >= 1, got {self.k}")
        if self.max_depth < 1:
            raise ValueError(f"max_depth must be >= 1, got {self.max_depth}")
        if self.iterations is None and (self.budget_ms is None or not 0 < self.budget_ms < math.inf):
            raise ValueError(f"give a positive finite budget_ms or a number of iterations, got {self.budget_ms}")
        if not 1 <= self.max_nodes <= TREE_NODES_MAX:
            raise ValueError(f"max_nodes must be in [1, {TREE_NODES_MAX}], got {self.max_nodes}")
        if self.iterations is not None and self.iterations < 1:
            raise ValueError(f"iterations must be >= 1, got {self.iterations}")
