"""DrakeOracle: the symbolic layer's geometric facts answered by IK and collision checks.

Each question (can the robot, standing on this level and holding this tool, grasp /
place / press this) becomes tool-frame targets (grasps.py) solved by whole-body IK
(ik.py) in an IK copy of the scene in which every object is anchored at the state's
pose (so IK has only the robot's joints). Answers, with their concrete solution
(base pose, arm q, grasp), are cached on disk per scene content and code version.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from pydrake.math import RigidTransform
from pydrake.planning import RobotDiagramBuilder

from drake_scenes import grasps as gr
from drake_scenes import robot_model as rm
from drake_scenes.ik import ArmIK, Attachment, IKSolution
from drake_scenes.shapes import object_geometry
from drake_scenes.world import (STAGE_BODY, World, axis_aligned, finish, parked_poses, populate, pose_to_transform,
                                 printable_absent)
from tamp.actions.ground_cache import cache_dir
from tamp.catalogue import Catalogue, ObjectType
from tamp.footprint import Footprint
from tamp.scenes import Scene, support_surface
from tamp.stance import climb_top_z, top_bases
from tamp.geometry_oracle import MetricFactTable, placement_pose, printed_pose
from tamp.state import ABSENT, OPEN, UP, Pose, State

CODE_VERSION = "reach-13"  # 2: stage-2 repairs budgeted (ik.MAX_REPAIRS); 3: FACT_ITERATIONS; 5: 8 repairs; 6: all arm seeds again;
#                            7: a climbable's base stays on the floor the climbable stands on; 8: rail grasps (ladder);
#                            9: a wall place tries spots along the whole wall (nearest the object first);
#                            10: ramp spots (ramp_spot); 11: a hand grasp must admit its approach;
#                            12: a slab no centred grasp takes is pinched against one finger (board by a wall)
#                            13: snug corner spots where no spot has the usual room (a crate beside one mid-platform)
_SOURCES = ("grasps.py", "ik.py", "reach.py", "robot_model.py", "world.py", "shapes.py")
STICK_RADIUS = 0.015
MAX_GRIP = 0.75  # widest footprint side held (a tray by its rim, with the fingers across it)
WALL_PLACE_HEIGHT = 1.0
# A wall place (stick the paper, hold a board against it) tries press points along the whole wall,
# the one nearest the object first: a fact asked with the object where the scene has it (the paper
# on the upper level's worktable) is about a stick from anywhere on that level, and the stretch of
# wall nearest the worktable is behind the upper level from the floor (factory/4, 6, 8 stick_paper).
# Spots every WALL_SPOT_STEP m (at most MAX_WALL_SPOTS, spread over the wall); one IK world serves
# them all (the object is not moved): a spot that fails costs ~0.01-0.2 s (factory/4).
WALL_SPOT_STEP = 1.5
MAX_WALL_SPOTS = 8
WALL_END_MARGIN = 0.5    # press points stay this far from a wall's ends (the corners)
MAX_SPOTS = 4  # place spots tried per question (the action model's spot first)
# m: a ramp spot is checked with the ramp this far above the floor (flat patches, 5 mm, pass under
# it as it is carried; its set-down is the refiner's to check)
RAMP_CLEARANCE = 0.02
# SNOPT major iterations per fact solve: a solve that converges does so in a few (~1.7 ms
# against ~17 ms for one that fails at the refiners' 60), and on the 364 facts of factory 6, 7,
# 8 and 10 a cap of 20 gave the same answers as 60 in 70 % of the time.
FACT_ITERATIONS = 20
# IK worlds kept per oracle (one per state digest, ~7 MB and ~0.1 s to build each): factory/8's
# search asks about ~46 hypothetical states in turn, and with 4 kept it built 131 worlds (13 s
# of its 39 s of facts).
IK_WORLDS = 32


@dataclass(frozen=True)
class ReachAnswer:
    """A geometric fact with the configuration that proves it (None when it does not hold)."""

    ok: bool
    solution: IKSolution | None = None
    place_pose: Pose | None = None  # where the object ends up (place questions)

    def __bool__(self) -> bool:
        return self.ok

    def as_dict(self) -> dict:
        return {"ok": self.ok, "solution": self.solution.as_dict() if self.solution else None,
                "place_pose": list(dataclasses.astuple(self.place_pose)) if self.place_pose else None}

    @staticmethod
    def from_dict(d: dict) -> "ReachAnswer":
        sol = IKSolution.from_dict(d["solution"]) if d.get("solution") else None
        pp = Pose(*d["place_pose"]) if d.get("place_pose") else None
        return ReachAnswer(bool(d["ok"]), sol, pp)


@dataclass(frozen=True)
class Level:
    """Where the robot stands: the base height and the region its base centre may occupy."""

    name: str
    z: float
    region: Footprint | None  # None: anywhere on the floor
    ignore: tuple[str, ...] = ()  # objects the robot stands on (not obstacles)
    off: tuple[Footprint, ...] = ()  # where the base centre may not be (a raised level beside a climbable's floor)
    bases: tuple[tuple[float, float, float], ...] | None = None  # the only base poses (a climbable's top), if fixed


class FixedBases:
    """A level's base region that is a few poses, not an area: `ArmIK.base_ring` yields these
    (when free) instead of its ring; as a region, (x, y) within 1 mm of one of them."""

    def __init__(self, bases: Sequence[tuple[float, float, float]]):
        self.bases = tuple(tuple(float(v) for v in b) for b in bases)

    def __call__(self, x: float, y: float) -> bool:
        return any(math.hypot(x - b[0], y - b[1]) <= 1e-3 for b in self.bases)


def _anchored_scene(scene: Scene, poses: dict[str, Pose], states: dict[str, dict[str, bool]]) -> Scene:
    """The scene with every object anchored at ``poses`` (IK then has only robot joints)."""
    cat = scene.catalogue
    objects = {n: (o if o.fixed else dataclasses.replace(o, fixed=True)) for n, o in cat.objects.items()}
    cat2 = dataclasses.replace(cat, objects=objects)
    return dataclasses.replace(scene, catalogue=cat2, poses=dict(poses), states=states)


def _scene_hash(scene: Scene) -> str:
    h = hashlib.sha256()
    h.update(CODE_VERSION.encode())
    for p in (scene.path, scene.catalogue.path):
        try:
            h.update(Path(p).read_bytes())
        except OSError:
            h.update(str(p).encode())
    h.update(rm.robot_urdf().encode())
    here = Path(__file__).parent
    # the ramp spots come from tamp.ramps (the refiner's spots too)
    for path in [here / name for name in _SOURCES] + [here.parent / "tamp" / "ramps.py"]:
        try:
            h.update(path.read_bytes())
        except OSError:
            pass
    return h.hexdigest()[:20]


def wall_offsets(length: float, near: float, opening: tuple[float, float] | None = None,
                 step: float = WALL_SPOT_STEP, most: int = MAX_WALL_SPOTS) -> list[float]:
    """Offsets along a wall of ``length`` m (from its centre) to press things onto: the one
    nearest ``near`` (kept off the ends) first, then points spread evenly over the wall, nearest
    to it first, none closer than half a step to one taken before. ``opening`` (its centre offset
    and width: a doorway) holds no press point."""
    half = max(0.0, 0.5 * length - WALL_END_MARGIN)
    first = max(-half, min(half, near))
    n = min(most, int(math.ceil(2 * half / step)) + 1) if half > 0 else 1
    cands = [first] + ([-half + 2 * half * k / (n - 1) for k in range(n)] if n > 1 else [0.0])
    if opening is not None:
        c, gap = opening[0], 0.5 * opening[1] + WALL_END_MARGIN
        cands += [a for a in (c - gap, c + gap) if -half <= a <= half]
        cands = [a for a in cands if abs(a - c) >= gap - 1e-9]
    out: list[float] = []
    for a in sorted(cands, key=lambda v: (abs(v - first), v)):
        if len(out) >= most:
            break
        if all(abs(a - b) >= 0.5 * step for b in out):
            out.append(a)
    return out


def wall_opening(wall: ObjectType) -> tuple[float, float] | None:
    """A wall's doorway (centre offset along it, width), as drake_scenes.shapes cuts it, or None."""
    op = wall.get("opening")
    return (float(op["offset"]), float(op["width"])) if op else None


class DrakeOracle:
    """Geometric facts of one scene from Drake IK and collision checks, cached on disk.

    ``level`` arguments name what the robot stands on ("floor", a climbable, "lift",
    "upper_floor"), or give a base height in metres; None reads it from the state.
    """

    def __init__(self, scene: Scene, cache: bool | str | Path = True, seed: int = 0,
                 max_bases: int = 8, worlds: int = IK_WORLDS) -> None:
        self.scene = scene
        self.catalogue: Catalogue = scene.catalogue
        self.seed = seed
        self.max_bases = max_bases
        self._worlds: OrderedDict[str, tuple[World, ArmIK]] = OrderedDict()
        self._max_worlds = worlds
        self._base: tuple[World, dict[str, Pose]] | None = None
        self._answers: dict[str, dict] = {}
        self.hits = 0
        self._topology = MetricFactTable(scene.catalogue)
        self.misses = 0
        self.cache_path: Path | None = None
        if cache:
            root = cache_dir() if cache is True else Path(cache)
            self.cache_path = root / f"reach_{scene.domain}_{scene.number:02d}_{_scene_hash(scene)}.jsonl"
            self._answers = self._load()

    # ---- public interface -----------------------------------------------------------
    def can_grasp(self, state: State, obj: str, level: str | float | None = None, tool: str | None = None) -> bool:
        return self.grasp(state, obj, level, tool).ok

    def can_place(self, state: State, obj: str, relation: str, support: str,
                  level: str | float | None = None) -> bool:
        return self.place(state, obj, relation, support, level).ok

    def can_press(self, state: State, switch: str, level: str | float | None = None, tool: str | None = None) -> bool:
        return self.press(state, switch, level, tool).ok

    def can_hold(self, obj: str) -> bool:
        """Whether the gripper can pick ``obj`` up at all: movable, with a grasp, not too wide."""
        o = self.catalogue[obj]
        return o.has("movable") and min(o.size[0], o.size[1]) <= MAX_GRIP and bool(gr.grasp_targets(o, Pose(0, 0, 0)))

    def door_to(self, state: State, place: str) -> str | None:
        """The door to open before driving to ``place`` (room topology, not geometry)."""
        return self._topology.door_to(state, place)

    def can_set_ramp(self, state: State, ramp: str, upper: str, aside: str | None = None) -> bool:
        if aside is None:
            return self.ramp_spot(state, ramp, upper).ok
        # the spot free with `aside` gone, and floor room for `aside` off it (where move_aside sets it)
        from tamp.ramps import aside_spots, ramp_zone
        ans = self.ramp_spot(state.without_bodies(aside, riders=True), ramp, upper)
        if not ans.ok or ans.place_pose is None:
            return False
        zone = ramp_zone(self.catalogue, ramp, ans.place_pose, rm.BASE_FOOTPRINT)
        return bool(aside_spots(state, aside, zone, ans.place_pose, self._floor_bounds()))

    def fits(self, obj: str, relation: str, support: str) -> bool:
        """Whether ``obj`` fits on / inside ``support`` by size alone (free space aside)."""
        cat = self.catalogue
        o, s = cat[obj], cat[support]
        if s.has("wall"):
            return relation == "on" and min(o.size) <= 0.05
        if relation == "on":
            if not s.has("surface"):
                return False
            if s.shape == "floor":
                return True
            inner = 0.04 if s.shape == "tray" else 0.0
            return gr.fits_footprint(o, Footprint(0, 0, s.size[0] - inner, s.size[1] - inner))
        if relation == "in":
            if not s.has("container"):
                return False
            rect = Footprint(0, 0, s.size[0] - 0.06, s.size[1] - 0.06)
            if not gr.fits_footprint(o, rect):
                return False
            if s.shape == "cabinet":
                return any(o.size[2] <= room - 0.02 for room in self._compartments(s))
            return True
        raise ValueError(f"relation must be 'on' or 'in', got '{relation}'")

    def grasp(self, state: State, obj: str, level: str | float | None = None, tool: str | None = None) -> ReachAnswer:
        """Grasp (or, holding a reach extender, touch with its tip) ``obj`` where the state has it."""
        if self._bodiless(state, obj, tool):
            return ReachAnswer(False)
        self._known(state, obj)
        lvl = self.level(state, level)
        stick = self._extender(tool)
        key = self._key(state, "grasp", obj, lvl, tool)

        def solve() -> ReachAnswer:
            world, ik = self._ik(state)
            pose = state.poses[obj]
            o = self.catalogue[obj]
            sets = [gr.stick_targets(o, pose, stick)] if stick else gr.grasp_target_sets(o, pose)
            ignore = self._ids(world, (obj,) + lvl.ignore + ((tool,) if stick else ()))
            # a hand grasp holds only if the fingers can come onto it from outside the object
            approach = 0.0 if tool else gr.APPROACH
            for targets in sets:   # a board's pinch only where no centred grasp is found
                sol = self._solve(ik, targets, lvl, ignore, stick, approach=approach,
                                  approach_ignore=self._ids(world, lvl.ignore))
                if sol is not None:
                    return ReachAnswer(True, sol)
            return ReachAnswer(False)

        return self._cached(key, solve)

    def place(self, state: State, obj: str, relation: str, support: str,
              level: str | float | None = None) -> ReachAnswer:
        """Put the held ``obj`` on / inside ``support`` at a free spot that IK reaches."""
        if self._bodiless(state, obj, support):
            return ReachAnswer(False)
        state = self._print_posed(state, obj)
        self._known(state, obj)
        self._known(state, support)
        if relation not in ("on", "in"):
            raise ValueError(f"relation must be 'on' or 'in', got '{relation}'")
        lvl = self.level(state, level)
        key = self._key(state, "place", obj, lvl, None, relation, support)

        def solve() -> ReachAnswer:
            if not self.fits(obj, relation, support):
                return ReachAnswer(False)
            world, ik = self._ik(state)
            o = self.catalogue[obj]
            ignore = self._ids(world, (obj,) + tuple(state.carried_with(obj)) + lvl.ignore)
            if self.catalogue[support].has("wall"):
                wall_ignore = ignore + self._ids(world, (support,))
                for targets in self._wall_targets(state, obj, support):
                    sol = self._solve(ik, targets, lvl, wall_ignore, 0.0)
                    if sol is not None:
                        return ReachAnswer(True, sol)
                return ReachAnswer(False)
            rng = np.random.default_rng(self.seed)
            # The action model's own spot first, so the fact and the pose it leads to agree.
            spots = []
            try:
                spot = placement_pose(state, obj, relation, support)
                # not onto what already stands there (IK does not see the held object itself)
                fp = Footprint(spot.x, spot.y, o.size[0] + 0.02, o.size[1] + 0.02, spot.yaw)
                # (on a surface only: inside a cabinet the other shelves' objects share the footprint)
                if relation == "in" or not any(
                        fp.overlaps(state.footprint(n)) for n in state.supported_by(support)
                        if n != obj and n in state.poses
                        and self.catalogue[n].shape not in ("patch", "wall", "door", "switch")):
                    spots.append(spot)
            except (ValueError, KeyError, IndexError):
                pass
            for spot in (spots + self._spots(state, obj, relation, support, rng))[:MAX_SPOTS]:
                sol = self._solve(ik, gr.place_targets(o, spot), lvl, ignore, 0.0, max_bases=3)
                if sol is not None:
                    return ReachAnswer(True, sol, spot)
            return ReachAnswer(False)

        return self._cached(key, solve)

    def press(self, state: State, switch: str, level: str | float | None = None, tool: str | None = None) -> ReachAnswer:
        """Press ``switch`` with the fingertips (or a held reach extender's tip)."""
        if self._bodiless(state, switch, tool):
            return ReachAnswer(False)
        self._known(state, switch)
        lvl = self.level(state, level)
        stick = self._extender(tool)
        key = self._key(state, "press", switch, lvl, tool)

        def solve() -> ReachAnswer:
            world, ik = self._ik(state)
            o, pose = self.catalogue[switch], state.poses[switch]
            centre = gr.room_centre(self.catalogue)
            targets = (gr.stick_press_targets(o, pose, centre, stick) if stick
                       else gr.press_targets(o, pose, centre))
            ignore = self._ids(world, (switch,) + lvl.ignore + ((tool,) if stick else ()))
            sol = self._solve(ik, targets, lvl, ignore, stick)
            return ReachAnswer(sol is not None, sol)

        return self._cached(key, solve)

    def ramp_spot(self, state: State, ramp: str, upper: str) -> ReachAnswer:
        """The first spot for ``ramp`` against ``upper`` (tamp.ramps) at which the ramp, held just
        clear of the floor, and the robot behind its low end with the arm tucked touch nothing
        (the ramp as the robot carries it there: attached to the tool frame of an IK world without
        its own body)."""
        if self._bodiless(state, ramp):
            return ReachAnswer(False)
        self._known(state, ramp)
        self._known(state, upper)
        lvl = self.level(state, "floor")
        key = self._key(state, "ramp", ramp, lvl, None, upper)

        def solve() -> ReachAnswer:
            from tamp.ramps import behind, ramp_spots
            cat = self.catalogue
            world, ik = self._ik(state.without_bodies(ramp))
            parts = [p for p in object_geometry(cat[ramp]).all_parts() if p.collide]
            for spot in ramp_spots(cat, state.poses, ramp, upper, self._floor_bounds()):
                base = behind(cat, ramp, spot, rm.BASE_FOOTPRINT[0])
                if not self.on_floor(base[0], base[1]):
                    continue
                q9 = np.r_[base, rm.Q_TUCKED]
                if ik.colliding(q9, lvl.z):
                    continue
                X_TW = ik.tool_pose(q9, lvl.z).inverse()
                X_WO = pose_to_transform(Pose(spot.x, spot.y, RAMP_CLEARANCE, spot.yaw))
                ik.attach([Attachment("shape", (), X_TW @ X_WO @ p.X, p.shape) for p in parts])
                try:
                    hit = ik.held_colliding(q9, lvl.z)
                finally:
                    ik.detach()
                if not hit:
                    return ReachAnswer(True, None, spot)
            return ReachAnswer(False)

        return self._cached(key, solve)

    def level(self, state: State, level: str | float | None) -> Level:
        """The robot's standing level: from a name, a height, or the state's robot_on."""
        cat = self.catalogue
        if level is None:
            level = state.robot_on()
        if isinstance(level, (int, float)):
            return Level(f"z={float(level):g}", float(level), None)
        if level == "floor" or cat[level].shape == "floor":
            return Level("floor", 0.0, None)
        o = cat[level]
        if level not in state.poses:
            raise ValueError(f"the robot cannot stand on '{level}': it is not in scene {self.scene.name}")
        p = state.poses[level]
        if o.has("climbable") and state.robot_on() == level:
            # standing on its top: the one base there (it cannot turn or drive up there)
            return Level(level, climb_top_z(o, p), None, (level,), bases=tuple(top_bases(o.size, p)))
        if o.has("climbable"):
            # A fact about climbing: from the climbable set down under the base, so any spot of the floor it
            # stands on, raised. On the lower floor it stays off the raised levels (the upper
            # floor's top is below a ladder's step there, so IK alone would let the base hover
            # above it, as if the ladder stood up there at its lower-floor height).
            z = climb_top_z(o, p)
            under = state.support_of(level)
            sup = under[1] if under else "floor"
            if sup in state.poses and cat[sup].has("level"):
                return Level(level, z, self._level_region(state, sup), (level,))
            if sup == "floor" or cat[sup].shape == "floor":
                half = 0.5 * min(o.size[0], o.size[1])
                return Level(level, z, None, (level,), self._raised(state, half))
            return Level(level, z, None, (level,))
        if o.shape == "lift":
            up = state.holds(UP, level)
            z = p.z + o.size[2] + (float(o.get("lift_height", 1.0)) if up else 0.0)
            return Level(level, z, Footprint(p.x, p.y, max(o.size[0] - 0.9, 0.05), max(o.size[1] - 0.6, 0.05), p.yaw))
        if o.has("level") or o.has("surface") or o.has("ramp"):
            return Level(level, p.z + o.size[2], self._level_region(state, level))
        raise ValueError(f"the robot cannot stand on '{level}'; valid: floor, climbables, the lift, levels")

    def _level_region(self, state: State, name: str) -> Footprint:
        """Where the base centre may stand on the raised level (or surface) ``name``."""
        p, o = state.poses[name], self.catalogue[name]
        return Footprint(p.x, p.y, o.size[0] - 0.6, o.size[1] - 0.6, p.yaw)

    def _raised(self, state: State, margin: float) -> tuple[Footprint, ...]:
        """The raised levels' footprints grown by ``margin`` (a climbable's half width)."""
        out = []
        for n, o in self.catalogue.objects.items():
            if o.has("level") and n in state.poses:
                p = state.poses[n]
                out.append(Footprint(p.x, p.y, o.size[0] + 2 * margin, o.size[1] + 2 * margin, p.yaw))
        return tuple(out)

    # ---- solving --------------------------------------------------------------------
    def _solve(self, ik: ArmIK, targets: Sequence[gr.ToolTarget], lvl: Level, ignore: list,
               stick: float, max_bases: int | None = None, approach: float = 0.0,
               approach_ignore: Sequence = ()) -> IKSolution | None:
        if stick:
            X = RigidTransform([0.0, 0.0, 0.5 * stick - gr.STICK_GRIP])
            ik.attach([Attachment("cylinder", (STICK_RADIUS, stick), X)])
        try:
            return ik.reach(targets, lvl.z, seed=self.seed, ignore=ignore,
                            allowed=self._allowed(lvl), max_bases=max_bases or self.max_bases,
                            extension=max(0.0, stick - gr.STICK_GRIP), iterations=FACT_ITERATIONS,
                            approach=approach, approach_ignore=approach_ignore)
        finally:
            if stick:
                ik.detach()

    def _allowed(self, lvl: Level) -> Callable[[float, float], bool]:
        if lvl.bases is not None:
            return FixedBases(lvl.bases)
        if lvl.region is not None:
            region = lvl.region
            return lambda x, y: region.contains(Footprint(x, y, 1e-3, 1e-3))
        if lvl.off:
            off = lvl.off
            return lambda x, y: self.on_floor(x, y) and not any(
                r.contains(Footprint(x, y, 1e-3, 1e-3)) for r in off)
        return self.on_floor

    def on_floor(self, x: float, y: float) -> bool:
        """Whether (x, y) lies on the floor the robot can drive to: inside the room, or in its
        'outside' area beyond the door (the floor's rectangle also covers the void beside that
        area, behind the walls, where no base pose can be reached)."""
        pt = Footprint(x, y, 1e-3, 1e-3)
        if not self._floor_rect().contains(pt):
            return False
        room = self.catalogue.room
        if "outside" not in room or "size" not in room:
            return True
        w, h = room["size"]
        (x0, y0), (x1, y1) = room["outside"]
        return (0.0 <= x <= w and 0.0 <= y <= h) or (x0 <= x <= x1 and y0 <= y <= y1)

    def _floor_bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The floor's rectangle as ((x0, x1), (y0, y1)) (tamp.ramps' bounds)."""
        fl = self._floor_rect()
        return (fl.x - 0.5 * fl.l, fl.x + 0.5 * fl.l), (fl.y - 0.5 * fl.w, fl.y + 0.5 * fl.w)

    def _floor_rect(self) -> Footprint:
        cat = self.catalogue
        for n, o in cat.objects.items():
            if o.shape == "floor":
                return Footprint(0.5 * o.size[0], 0.5 * o.size[1], o.size[0], o.size[1])
        size = cat.room.get("size", [10.0, 10.0])
        return Footprint(0.5 * size[0], 0.5 * size[1], size[0], size[1])

    def _extender(self, tool: str | None) -> float:
        if tool is None:
            return 0.0
        o = self.catalogue[tool]
        return max(o.size) if o.has("reach_extender") else 0.0

    def _spots(self, state: State, obj: str, relation: str, support: str, rng) -> list[Pose]:
        cat = self.catalogue
        o, s = cat[obj], cat[support]
        states = {n: {"open": state.holds(OPEN, n), "up": state.holds(UP, n)} for n in state.poses}
        levels: list[int | None] = [None]
        if relation == "in" and len(s.levels) > 1:
            levels = [i for i, room in enumerate(self._compartments(s)) if o.size[2] <= room - 0.02]
        out: list[Pose] = []
        for lv in levels:
            if s.shape == "floor":
                p = state.poses[obj]
                rect, z = Footprint(p.x, p.y, 2.0, 2.0), 0.0
            else:
                surf = support_surface(cat, state.poses, states, support, relation, lv)
                rect, z = surf.rect, surf.z
            others = [state.footprint(n) for n in state.supported_by(support)
                      if n != obj and n in state.poses and cat[n].shape not in ("patch", "wall", "door", "switch")]
            found = gr.free_spots(o, rect, z, others, rng, count=3)
            # no room at the usual clearance: the snug corners (only then, so a fact that held
            # before is answered as before)
            out.extend(found or gr.corner_spots(o, rect, z, others))
        return out

    def _wall_targets(self, state: State, obj: str, wall: str) -> list[list[gr.ToolTarget]]:
        """Press ``obj`` flat onto the wall's face at a reachable height: one target list per press
        point along the wall (``wall_offsets``), the point nearest to where the object is now first."""
        w, p = self.catalogue[wall], state.poses[wall]
        c, s_ = math.cos(p.yaw), math.sin(p.yaw)
        thin = min(self.catalogue[obj].size)
        sw = dataclasses.replace(w, size=(w.size[1] + 2 * thin, 0.2, 0.2))
        centre = gr.room_centre(self.catalogue)
        o = state.poses[obj]
        lx, _ = Footprint(p.x, p.y, w.size[0], w.size[1], p.yaw).to_local(o.x, o.y)
        return [gr.press_targets(sw, Pose(p.x + c * a, p.y + s_ * a, WALL_PLACE_HEIGHT, p.yaw + math.pi / 2), centre)
                for a in wall_offsets(w.size[0], lx, wall_opening(w))]

    @staticmethod
    def _compartments(s: ObjectType) -> list[float]:
        """Free height above each inside level of a cabinet (to the next level or the top)."""
        tops = list(s.levels[1:]) + [s.size[2] - 0.03]
        return [t - lv - 0.02 for lv, t in zip(s.levels, tops)]

    # ---- IK worlds ---------------------------------------------------------------------
    def ik_world(self, state: State) -> tuple[World, ArmIK]:
        """The IK copy of the scene with every object anchored at the state's poses (cached)."""
        return self._ik(state)

    def base_region(self, lvl: Level) -> Callable[[float, float], bool]:
        """Whether a base centre (x, y) lies where the robot may stand on level ``lvl``."""
        return self._allowed(lvl)

    def _ik(self, state: State) -> tuple[World, ArmIK]:
        """The state's IK world: the scene's anchored world (built once), in a new ArmIK whose
        contexts move, add or drop the objects that differ from the scene and set the doors and
        lift as the state has them (~20 ms, against ~150 ms to build a world per state)."""
        digest = self._digest(state)
        hit = self._worlds.get(digest)
        if hit is not None:
            self._worlds.move_to_end(digest)
            return hit
        base, homes = self._base_world()
        ik = ArmIK(base.diagram, base.plant, base.scene_graph, base.robot)
        want = {n: state.poses[n] for n in self._present(state) if n in state.poses}
        ids = dict(base.geometry_ids)
        drop, add, owners = [], [], []
        stage = base.plant.GetBodyFrameIdOrThrow(base.plant.GetBodyByName(STAGE_BODY).index())
        for n, gids in base.geometry_ids.items():
            pose, home = want.get(n), homes.get(n)
            if pose is None and home is not None and n not in self.scene.poses:
                continue                      # not printed: stays parked
            if pose is not None and home is not None and pose.as_list() == home.as_list():
                continue
            drop += gids
            ids[n] = ()
            if pose is None:
                continue
            X_WO = pose_to_transform(pose)
            for k, part in enumerate(p for p in object_geometry(self.catalogue[n]).all_parts() if p.collide):
                X, shape = axis_aligned(X_WO @ part.X, part.shape)
                add.append((f"{n}/{part.name}@{digest}.{k}", shape, X))
                owners.append(n)
        new = ik.edit_world(drop, add, stage)
        for n, g in zip(owners, new):
            ids[n] = ids[n] + (g,)
        ctx = ik.check_context
        for n, v in self.scene.states.items():
            for key, fact in (("open", OPEN), ("up", UP)):
                if key in v and n in base.joints:
                    base.set_state(n, key, state.holds(fact, n), ctx)
        ik.set_world_positions(base.plant.GetPositions(base.plant_context(ctx)))
        world = dataclasses.replace(base, geometry_ids=ids, context=base.context)
        self._worlds[digest] = (world, ik)
        while len(self._worlds) > self._max_worlds:
            self._worlds.popitem(last=False)
        return world, ik

    def _base_world(self) -> tuple[World, dict[str, Pose]]:
        """The scene with every object anchored where the scene has it (unprinted ones parked) and a
        stage body for moved ones; with each object's pose there."""
        if self._base is None:
            homes = dict(self.scene.poses)
            homes.update(parked_poses(self.scene))
            states = {n: dict(v) for n, v in self.scene.states.items()}
            builder, parts = populate(RobotDiagramBuilder(time_step=0.0),
                                      _anchored_scene(self.scene, dict(self.scene.poses), states), 0.0,
                                      anchor_movables=True)
            self._base = (finish(builder, parts), homes)
        return self._base

    @staticmethod
    def _ids(world: World, names: Sequence[str]) -> list:
        return [g for n in names if n in world.geometry_ids for g in world.geometry_ids[n]]

    def _bodiless(self, state: State, *names: str | None) -> bool:
        """Whether one of `names` is not in the world of `state`: absent from the scene and either
        not printable (no body anywhere) or not printed yet (absent(x) holds: its body is parked),
        so the geometry cannot answer for it. A printed object is answered like any other."""
        cat = self.catalogue
        return any(n is not None and n in self.scene.absent
                   and (state.holds(ABSENT, n) or not cat[n].has("printable")) for n in names)

    def _print_posed(self, state: State, obj: str) -> State:
        """`state` with a printed object that has no pose in it (held since it was printed) where
        the printer made it, as a scene object without one keeps its scene pose."""
        if obj in state.poses or obj not in self.scene.absent or state.holds(ABSENT, obj):
            return state
        pose = printed_pose(state, obj)
        return state if pose is None else state.replace(poses={obj: pose})

    def _present(self, state: State) -> list[str]:
        """The objects standing in `state`'s world: the scene's, plus those printed in it (an
        unprinted one stays parked in the IK world)."""
        return list(self.scene.poses) + [n for n in printable_absent(self.scene)
                                         if not state.holds(ABSENT, n) and n in state.poses]

    def _known(self, state: State, name: str) -> None:
        if name not in state.poses:
            from tamp.errors import suggest
            raise ValueError(f"no object '{name}' with a pose in scene {self.scene.name}"
                             + suggest(name, list(state.poses)))

    # ---- cache ------------------------------------------------------------------------
    def _digest(self, state: State) -> str:
        h = hashlib.sha256()
        for n in sorted(state.poses):
            h.update(f"{n}:{state.poses[n].as_list()};".encode())
        for f in sorted(state.facts):
            if f[0] in (OPEN, UP, ABSENT):   # absent: the object is parked whatever its pose says
                h.update(repr(f).encode())
        return h.hexdigest()[:16]

    def _key(self, state: State, kind: str, obj: str, lvl: Level, tool: str | None, *rest: str) -> str:
        name = lvl.name if lvl.bases is None else [lvl.name, [[round(v, 4) for v in b] for b in lvl.bases]]
        return json.dumps([kind, obj, name, round(lvl.z, 4), tool, *rest, self.seed, self.max_bases,
                           self._digest(state)])

    def _cached(self, key: str, solve: Callable[[], ReachAnswer]) -> ReachAnswer:
        d = self._answers.get(key)
        if d is not None:
            self.hits += 1
            return ReachAnswer.from_dict(d)
        self.misses += 1
        ans = solve()
        self._answers[key] = ans.as_dict()
        self._save(key)
        return ans

    def _load(self) -> dict[str, dict]:
        """Answers from the scene's append-only cache log; a torn or corrupt line is skipped."""
        if self.cache_path is None or not self.cache_path.exists():
            return {}
        out: dict[str, dict] = {}
        try:
            with open(self.cache_path) as f:
                for line in f:
                    try:
                        rec = json.loads(line)
                        out[rec["k"]] = rec["v"]
                    except (ValueError, KeyError, TypeError):
                        continue  # a corrupt record is only lost time
        except OSError:
            return {}
        return out

    def _save(self, key: str) -> None:
        # One appended line per new answer: O(1) per answer, and an interrupted run
        # keeps everything it computed (the old whole-file rewrite cost ~0.2 s each).
        if self.cache_path is None:
            return
        self.cache_path.parent.mkdir(parents=True, exist_ok=True)
        line = json.dumps({"k": key, "v": self._answers[key]}) + "\n"
        with open(self.cache_path, "a") as f:
            f.write(line)
