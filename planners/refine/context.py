"""The context one plan's refinement runs in, passed explicitly to every motion helper.

As Drake keeps the model immutable and the state in a context handed to each call, the refiner's
helpers (planners.refine.motions, tip, placing, pull, manip, move, tools, ramp, level, printer)
hold no state of their own beyond their declared collaborators: the scene, the oracle, the
collision worlds, the seed stream, the deadline, the statistics and the memos live here, and a
helper reads or writes them through the `StepContext` it was built with.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes.reach import DrakeOracle
from drake_scenes.world import World, build_world
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState, Grasp
from planners.motion import BaseRoadmap, Bounds, PlanStats
from planners.refine.common import PER_MOTION_LIMIT, RefinementCache, RefineStats
from planners.refine.worlds import FastSync, fast_sync, room_bounds, val_sync
from planners.routes import RouteBook
from planners.validate import ValidationSync
from tamp.scenes import Scene

__all__ = ["Memos", "StepContext"]


@dataclass
class Memos:
    """What one plan's refinement remembers between its steps (all keyed by the geometric state
    they hold in, GeoState.env_key, so a step in another state never reads a stale answer).

    `base_queries`: base queries per world state (a roadmap is grown from the second on);
    `roadmaps`: those roadmaps; `tips`: a held tool's tip IK (planners.refine.tip); `solutions`:
    the IK solution a manipulation starts from, so that the move before it drives to the same
    base; `carry`: the carry posture per solution; `unreachable`: bases no base path reached
    (pockets between furniture), left out of the next manipulation's solutions; `openings`: where
    the fingers close on an object per grasp pose (planners.refine.tip, not state-keyed: an
    object's own geometry decides it)."""

    base_queries: dict[str, int] = field(default_factory=dict)
    roadmaps: dict[str, BaseRoadmap] = field(default_factory=dict)
    tips: dict = field(default_factory=dict)
    solutions: dict = field(default_factory=dict)
    carry: dict = field(default_factory=dict)
    unreachable: dict = field(default_factory=dict)
    openings: dict = field(default_factory=dict)


@dataclass
class StepContext:
    """Everything a refinement step reads besides its step: the scene and its oracle, the three
    collision worlds (`fast`: the planner's inflated copy; `real`: the real geometry, boolean and
    fast; `val`: the validator's checker), the Drake world and its context (forward kinematics of
    the tool and the gripper), the room's bounds, the seed stream, the deadline, the statistics,
    the memos and the routes driven so far (shared with the search's RefinementCache)."""

    scene: Scene
    oracle: DrakeOracle
    seed: int
    deadline: float
    simplify: bool
    cache: RefinementCache | None
    fast: FastSync
    real: FastSync
    val: ValidationSync
    world: World
    drake_context: Any
    bounds: Bounds
    routes: RouteBook
    stats: RefineStats = field(default_factory=RefineStats)
    memos: Memos = field(default_factory=Memos)
    # the plan being refined and the step at hand (a climbable's drop looks ahead to its climbs)
    steps: tuple = ()
    syms: tuple = ()
    index: int = 0
    forced_spot: object = None      # the one spot a climbable's drop tries (refine_plan's climb spans)
    _draws: int = 0
    _spans: list[tuple[float, float]] = field(default_factory=list)   # timed spans already counted

    @classmethod
    def create(cls, scene: Scene, oracle: DrakeOracle, seed: int, deadline: float, simplify: bool,
               cache: RefinementCache | None) -> StepContext:
        """The context of one plan's refinement: `deadline` in time.perf_counter() seconds,
        `simplify` the full path simplification of a final plan (else the cheap in-search one)."""
        world = build_world(scene)
        return cls(scene, oracle, seed, deadline, simplify, cache, fast=fast_sync(scene),
                   real=fast_sync(scene, 0.0), val=val_sync(scene), world=world,
                   drake_context=world.new_context(), bounds=room_bounds(scene),
                   routes=cache.routes if cache is not None else RouteBook())

    # ---- the seed stream and the deadline ---------------------------------------------
    def next_seed(self) -> int:
        """The next seed of this refinement's stream (deterministic for the plan's seed)."""
        self._draws += 1
        return (self.seed * 7919 + self._draws) % (2**31 - 2)

    def limit(self) -> float:
        """Seconds one motion query may take: PER_MOTION_LIMIT within what is left; a TIMEOUT
        failure when nothing is left."""
        left = self.deadline - time.perf_counter()
        if left <= 0.01:
            raise StepFailure("no time left within the refinement time limit", Blocked(Kind.TIMEOUT))
        return min(PER_MOTION_LIMIT, left)

    # ---- the worlds -----------------------------------------------------------------
    def valid(self, geo: GeoState, grasp: Grasp | None, ignored: Sequence[str] = ()) -> Callable:
        """A validity test of configurations q9 on the planner's inflated world as in `geo`
        (holding `grasp`, `ignored` left out). One checker serves every test: it is synced to
        `geo` now, so a test is valid until the next sync."""
        self.fast.sync(geo, grasp, ignored)
        fc, z = self.fast.fc, geo.level_z
        return lambda q: fc.free(q, z)

    def val_free(self, geo: GeoState) -> bool:
        """Whether the robot touches nothing at geo.q on the real geometry (the validator's check)."""
        self.val.sync(geo, geo.grasp)
        return self.val.free(geo.q, geo.level_z)

    def tool_pose(self, q9, z: float) -> RigidTransform:
        """The tool frame in the world with the robot at q9 on a level at height z."""
        self.world.set_robot(q9, z, self.drake_context)
        return self.world.tool_pose(self.drake_context)

    def gripper_pose(self, q9, z: float) -> RigidTransform:
        """The gripper frame in the world with the robot at q9 on a level at height z."""
        self.world.set_robot(q9, z, self.drake_context)
        return self.world.gripper_pose(self.drake_context)

    def held_in_tool(self, g: Grasp):
        """The held object's pose in the tool frame (4x4)."""
        X_GT = self.world.robot.tool_frame.GetFixedPoseInBodyFrame()
        return (X_GT.inverse() @ RigidTransform(np.reshape(g.X_GO, (4, 4)))).GetAsMatrix4()

    # ---- statistics -----------------------------------------------------------------
    def account(self, kind: str, t0: float) -> None:
        """Add the time since `t0` to the statistic `kind` (ik_s, oracle_s, motion_s), less what
        calls within it already counted: a place's IK loop checks carry postures with IK of
        their own, an arm motion falls back to one on the real geometry (each second counted once)."""
        now = time.perf_counter()
        inner = sum(e - s for s, e in self._spans if s >= t0)
        self._spans = [sp for sp in self._spans if sp[0] < t0] + [(t0, now)]
        setattr(self.stats, kind, getattr(self.stats, kind) + max(0.0, now - t0 - inner))

    def count_motion(self, st: PlanStats, t0: float) -> None:
        """One motion query done, started at `t0`."""
        self.stats.motions += 1
        self.account("motion_s", t0)
