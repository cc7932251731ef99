"""Symbolic move costs from the base's travel distance instead of a flat nominal duration.

A drive from where the robot is to a place costs a fixed part (tucking the arm, turning, the
approach) plus the straight-line distance between the two places' positions in the initial
scene, stretched for the detours around furniture, at the base's top speed. Where either place
has no position (a level, an object not placed yet) the nominal duration stands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from tamp.actions.grounding import Operator
from tamp.state import ROBOT_AT, State

BASE_SPEED = 1.0      # m/s, drake_scenes.robot_model.BASE_MAX_SPEED (tamp cannot import drake_scenes)
FIXED_S = 3.0         # turning, the approach and the arm's tuck: an estimate (see bench/move_cost_fit.py)
DETOUR = 1.3          # planned base paths vs the straight distance: an estimate (see bench/move_cost_fit.py)


@dataclass
class TravelCosts:
    """`StepCost` for the task search: moves cost by travel distance, other actions their duration."""

    positions: dict[str, tuple[float, float]]
    fixed_s: float = FIXED_S
    detour: float = DETOUR
    speed: float = BASE_SPEED
    _memo: dict[tuple[str, str], float] = field(default_factory=dict, repr=False)

    @staticmethod
    def of(state: State, robot_start: tuple[float, float, float] | None = None) -> "TravelCosts":
        pos = {n: (p.x, p.y) for n, p in state.poses.items()}
        if robot_start is not None:
            pos["start"] = (robot_start[0], robot_start[1])
        return TravelCosts(pos)

    def drive_s(self, a: str, b: str) -> float | None:
        """Seconds of a drive from place a to place b, or None where one has no position."""
        key = (a, b)
        v = self._memo.get(key)
        if v is None and key not in self._memo:
            pa, pb = self.positions.get(a), self.positions.get(b)
            v = None if pa is None or pb is None else \
                self.fixed_s + self.detour * math.hypot(pa[0] - pb[0], pa[1] - pb[1]) / self.speed
            # multiples of 1/1024 s keep sums exact (the relaxed task's sweep relies on that elsewhere)
            v = None if v is None else round(v * 1024.0) / 1024.0
            self._memo[key] = v
        return v

    def __call__(self, facts: frozenset, op: Operator) -> float:
        if op.schema.verb != "move to" or not op.args:
            return op.cost
        here = next((f[1] for f in facts if f[0] == ROBOT_AT), None)
        v = self.drive_s(here, op.args[0]) if here is not None else None
        return op.cost if v is None else v


__all__ = ["TravelCosts", "BASE_SPEED", "FIXED_S", "DETOUR"]
