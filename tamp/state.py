"""The symbolic state: facts over objects plus the metric pose of every object.

Facts are tuples of strings, e.g. ("on", "milk", "fridge"). Equality and
hashing use the facts only; poses are the last known metric data (from the
scene, or from geometric refinement) and travel along for geometry and
learning.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

from tamp.catalogue import Catalogue
from tamp.footprint import Footprint

Fact = tuple[str, ...]

# Relations (paper, Table I)
ON = "on"              # OnTop(a, b)
IN = "in"              # Inside(a, b)
NEAR = "near"          # Near(a, b), stored in both directions
HOLDING = "holding"    # ConnectedTo(robot, a): the gripper holds a
ROBOT_AT = "robot_at"  # the robot's base is next to an object (or at "start")
ROBOT_ON = "robot_on"  # what the robot stands on: floor, a climbable, the lift, upper_floor
# Object states
OPEN = "open"
SWITCHED_ON = "switched_on"
DIRTY = "dirty"
UP = "up"              # the lift is raised
STICKY = "sticky"
STUCK = "stuck"        # stuck(paper, wall)
FUELED = "fueled"
CUT = "cut"
WELDED = "welded"
PAINTED = "painted"
DRILLED = "drilled"
DRIVEN = "driven"      # driven(screw, board)
FIXED = "fixed"        # fixed(board, wall)
ABSENT = "absent"      # a printable object not (yet) in the scene

STATE_FACT = {"open": OPEN, "switched_on": SWITCHED_ON, "dirty": DIRTY, "up": UP}

# Two footprints on the same level closer than this are Near (the paper's
# "close to"); the definition of the relation, not a reachability rule.
NEAR_GAP = 0.5


@dataclass(frozen=True)
class Pose:
    """Metric pose of an object's footprint centre and base height; yaw in radians."""

    x: float
    y: float
    z: float
    yaw: float = 0.0

    def as_list(self) -> list[float]:
        return [round(self.x, 4), round(self.y, 4), round(self.z, 4), round(self.yaw, 4)]


@dataclass(frozen=True)
class State:
    """An immutable symbolic state of one scene; hashable by its facts."""

    facts: frozenset[Fact]
    domain: str = field(compare=False)
    scene: str = field(compare=False, default="")
    objects: tuple[str, ...] = field(compare=False, default=())
    poses: Mapping[str, Pose] = field(compare=False, default_factory=dict, repr=False)
    catalogue: Catalogue | None = field(compare=False, default=None, repr=False)

    def __post_init__(self):
        if not isinstance(self.poses, MappingProxyType):
            object.__setattr__(self, "poses", MappingProxyType(dict(self.poses)))

    def holds(self, *fact: str) -> bool:
        return tuple(fact) in self.facts

    def __contains__(self, fact: Fact) -> bool:
        return fact in self.facts

    def matching(self, predicate: str, *args: str | None) -> Iterator[Fact]:
        """Facts of `predicate` whose leading arguments equal `args` (None matches any)."""
        for f in self.facts:
            if f[0] == predicate and all(a is None or a == f[i + 1] for i, a in enumerate(args)):
                yield f

    def support_of(self, obj: str) -> tuple[str, str] | None:
        """(relation, support) for what `obj` stands on or is inside, or None if held."""
        for f in self.facts:
            if f[0] in (ON, IN) and f[1] == obj:
                return f[0], f[2]
        return None

    def held(self) -> str | None:
        for f in self.facts:
            if f[0] == HOLDING:
                return f[1]
        return None

    def robot_at(self) -> str | None:
        for f in self.facts:
            if f[0] == ROBOT_AT:
                return f[1]
        return None

    def robot_on(self) -> str:
        for f in self.facts:
            if f[0] == ROBOT_ON:
                return f[1]
        return "floor"

    def supported_by(self, support: str) -> list[str]:
        """Objects directly on or inside `support`."""
        return sorted(f[1] for f in self.facts if f[0] in (ON, IN) and f[2] == support)

    def carried_with(self, obj: str) -> list[str]:
        """Everything that moves when `obj` moves (on or in it, recursively)."""
        out, todo = [], [obj]
        while todo:
            for child in self.supported_by(todo.pop()):
                out.append(child)
                todo.append(child)
        return sorted(out)

    def pose(self, name: str) -> Pose:
        return self.poses[name]

    def without_bodies(self, *names: str, riders: bool = False) -> State:
        """This state with `names` (and, `riders`, what they carry) out of the geometric world: no
        pose, so no body in an oracle's world (the facts stay: a "what if it were gone" question)."""
        gone = set(names)
        if riders:
            gone.update(r for n in names for r in self.carried_with(n))
        return replace(self, poses={n: p for n, p in self.poses.items() if n not in gone})

    def footprint(self, name: str) -> Footprint:
        assert self.catalogue is not None
        p, o = self.poses[name], self.catalogue[name]
        return Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw)

    def replace(self, add: Iterable[Fact] = (), remove: Iterable[Fact] = (),
                poses: Mapping[str, Pose] | None = None,
                objects: tuple[str, ...] | None = None) -> State:
        """A new state with facts removed then added (and poses updated)."""
        facts = (self.facts - frozenset(remove)) | frozenset(add)
        new_poses = dict(self.poses)
        if poses:
            new_poses.update(poses)
        return State(facts=facts, domain=self.domain, scene=self.scene,
                     objects=self.objects if objects is None else objects,
                     poses=new_poses, catalogue=self.catalogue)

    def describe(self) -> list[str]:
        """Facts as readable strings, sorted."""
        return sorted(f"{f[0]}({', '.join(f[1:])})" for f in self.facts)


def yaw_rad(deg: float) -> float:
    return math.radians(deg)
