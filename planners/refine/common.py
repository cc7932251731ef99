"""Shared pieces of motion refinement: constants, the refinement cache and statistics."""

from __future__ import annotations

from dataclasses import dataclass, field

from drake_scenes import robot_model as rm
from drake_scenes.grasps import APPROACH  # noqa: F401  (m: pre-grasp / pre-press back-off along the tool axis)
from planners.routes import RouteBook
from tamp.state import Pose, State

LIFT = 0.06              # m: lift after a grasp, descent before a release
LIFT_CONTACT = 0.2       # the first 20 % (1.2 cm) of a lift-off touches the support
CLIMB_SPEED = 0.2        # m/s of base height change (climbing, lift, ramp)
DOOR_SECONDS = 1.5       # a door swing
OPERATE_SECONDS = 1.0    # a tool at work on its target (scrub, glue, weld...) with the arm still
PER_MOTION_LIMIT = 2.0   # s cap of one OMPL query (a free path takes 30-500 ms; one not found in 2 s seldom exists)
ROADMAP_AFTER = 2        # grow a roadmap for a world state from its second base query on
PARK = Pose(-50.0, -50.0, -50.0, 0.0)  # consumed objects (fuel) leave the world
SPEEDS = (rm.BASE_MAX_SPEED, rm.BASE_MAX_YAW_RATE, rm.ARM_MAX_JOINT_SPEED)


def posed(sym: State, geo) -> State:
    """The symbolic state with every pose the geometric state `geo` has (where things now rest)."""
    return sym.replace(poses=geo.poses)


# ------------------------------------------------------------------------------- caching


@dataclass
class RefinementCache:
    """Refined steps keyed by (step, geometric state before it, look-ahead, seed, simplify), and the
    base routes driven so far (shared by the refinements of one search's proposals)."""

    entries: dict = field(default_factory=dict)
    hits: int = 0
    misses: int = 0
    routes: RouteBook = field(default_factory=RouteBook)

    def get(self, key):
        v = self.entries.get(key)
        if v is None:
            self.misses += 1
        else:
            self.hits += 1
        return v

    def put(self, key, value) -> None:
        self.entries[key] = value


@dataclass
class RefineStats:
    steps: int = 0
    motions: int = 0
    motion_s: float = 0.0
    ik_s: float = 0.0
    oracle_s: float = 0.0
    validation_s: float = 0.0
    cache_hits: int = 0
    roadmaps: int = 0

    def as_dict(self) -> dict:
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in self.__dict__.items()}

