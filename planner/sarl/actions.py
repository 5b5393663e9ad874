"""SARL's discrete action sets (CrowdNav's ``build_action_space``).

Holonomic (the paper's testbed): index 0 is "stop", then for each of ``rotation_samples`` headings
evenly spaced over 360 degrees (world frame, starting at +x) the ``speed_samples`` speeds
``(exp((i + 1) / speed_samples) - 1) / (e - 1) * v_pref``, i = 0..speed_samples-1: 1 + 5 x 16 = 81
actions, each a world-frame velocity ``(vx, vy)``.

Unicycle (CrowdNav's unicycle variant): index 0 is "stop" (speed 0, no turn), then for each of
``rotation_samples`` turns evenly spaced over [-45, 45] degrees (ends included) the same speeds; each
action is ``(speed, turn)``: the heading changes by ``turn`` and the robot moves ``speed * dt`` along the
new heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HOLONOMIC = "holonomic"
UNICYCLE = "unicycle"
KINEMATICS = (HOLONOMIC, UNICYCLE)


def speeds(v_pref: float, speed_samples: int = 5) -> np.ndarray:
    """The exponentially spaced speeds, slowest first."""
    i = np.arange(speed_samples, dtype=float)
    return (np.exp((i + 1.0) / speed_samples) - 1.0) / (math.e - 1.0) * float(v_pref)


@dataclass(frozen=True)
class SARLActions:
    """An action table of one kinematics. ``table`` is (A, 2): ``(vx, vy)`` (holonomic) or
    ``(speed, turn)`` (unicycle)."""

    kinematics: str = HOLONOMIC
    v_pref: float = 1.0
    speed_samples: int = 5
    rotation_samples: int = 16
    max_turn: float = math.pi / 4

    def __post_init__(self):
        if self.kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {', '.join(KINEMATICS)}, got {self.kinematics!r}")
        if self.speed_samples < 1 or self.rotation_samples < 1 or self.v_pref <= 0:
            raise ValueError("speed_samples and rotation_samples must be >= 1 and v_pref > 0")

    @property
    def table(self) -> np.ndarray:
        v = speeds(self.v_pref, self.speed_samples)
        if self.kinematics == HOLONOMIC:
            rot = np.linspace(0.0, 2.0 * np.pi, self.rotation_samples, endpoint=False)
        else:
            rot = np.linspace(-self.max_turn, self.max_turn, self.rotation_samples)
        r, s = np.meshgrid(rot, v, indexing="ij")  # rotations outer, speeds inner (itertools.product order)
        r, s = r.ravel(), s.ravel()
        if self.kinematics == HOLONOMIC:
            rest = np.stack([s * np.cos(r), s * np.sin(r)], axis=1)
        else:
            rest = np.stack([s, r], axis=1)
        return np.concatenate([np.zeros((1, 2)), rest], axis=0)

    def __len__(self) -> int:
        return 1 + self.speed_samples * self.rotation_samples

    def to_dict(self) -> dict:
        return {"kinematics": self.kinematics, "v_pref": self.v_pref, "speed_samples": self.speed_samples,
                "rotation_samples": self.rotation_samples, "max_turn": self.max_turn}

    @classmethod
    def from_dict(cls, d: dict) -> "SARLActions":
        return cls(str(d["kinematics"]), float(d["v_pref"]), int(d["speed_samples"]),
                   int(d["rotation_samples"]), float(d.get("max_turn", math.pi / 4)))
