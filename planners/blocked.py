"""What a failed refinement tells the search to prune: a typed `Blocked`, read by field.

The refiner raises a `StepFailure` carrying a `Blocked`; the search (planners.tamp_search)
decides from its `kind` where the failed grounding is blocked (in one state, wherever the
same objects surround it, everywhere) and from `doors` whether a drive was sealed off by
open doors alone. The other fields name what the failure is about, for messages and tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Kind(str, Enum):
    """Why a step failed. IK failures (`cannot_*`) say a geometric fact of the grounded action
    does not hold; motion failures (`no_*`) depend on where everything is."""

    TIMEOUT = "timeout"                  # the refinement's deadline passed
    UNREFINABLE = "unrefinable"          # no skill refines this step (or this grounding)
    INVALID_PLAN = "invalid_plan"        # the refined plan failed independent validation
    # IK found no solution: a geometric fact of the action does not hold
    CANNOT_GRASP = "cannot_grasp"
    CANNOT_PLACE = "cannot_place"
    CANNOT_PRESS = "cannot_press"
    CANNOT_REACH = "cannot_reach"
    CANNOT_DROP = "cannot_drop"
    CANNOT_INSERT = "cannot_insert"
    CANNOT_STAND = "cannot_stand"
    # no collision-free motion
    NO_PATH = "no_path"
    NO_BASE_POSE = "no_base_pose"
    NO_ARM_PATH = "no_arm_path"
    NO_APPROACH = "no_approach"
    NO_RETREAT = "no_retreat"
    NO_BASE = "no_base"                  # a straight base move collides
    NO_CLIMB = "no_climb"                # a straight climbing move collides
    DOOR_BLOCKED = "door_blocked"        # a door leaf or a lift platform hits the robot
    PATH_BLOCKED = "path_blocked"        # a pulled object's path off its support goes through things
    LEVEL_MISMATCH = "level_mismatch"    # the IK solution stands at another height than the robot
    # the geometric state contradicts the step
    NOT_HOLDING = "not_holding"
    NOT_EMPTY = "not_empty"
    NOT_ABSENT = "not_absent"
    NOT_AT = "not_at"
    NO_PRINTER = "no_printer"
    PRINTER_OCCUPIED = "printer_occupied"
    TOUCHES_ROBOT = "blocked"            # what the step makes would stand in the robot

    def __str__(self) -> str:
        return self.value


# IK failures: a geometric fact of the grounded action does not hold (banned after a few states)
FACT_KINDS = frozenset({Kind.CANNOT_GRASP, Kind.CANNOT_PLACE, Kind.CANNOT_PRESS, Kind.CANNOT_REACH,
                        Kind.CANNOT_DROP})
# a move that finds no base pose / no path: blocked wherever its move context holds
MOVE_KINDS = frozenset({Kind.NO_BASE_POSE, Kind.NO_PATH})
# failures a manipulation retries from another base
RETRY_KINDS = frozenset({Kind.NO_APPROACH, Kind.NO_RETREAT, Kind.NO_ARM_PATH, Kind.NO_PATH})


@dataclass(frozen=True)
class Blocked:
    """The fact a refinement failure blocks: its kind and what it is about.

    `obj`: the object or place (the grasped object, a drive's goal place, a door);
    `level`: where the robot stood; `tool`: what it worked with ("hand" for the bare hand);
    `relation` / `support`: a place's "on" / "in" and what it was put on;
    `doors`: the open doors that alone seal a drive's goal off; `action`: the schema an
    unrefinable failure is about; `others`: further objects named (what occupies a printer).
    """

    kind: Kind
    obj: str | None = None
    level: str | None = None
    tool: str | None = None
    relation: str | None = None
    support: str | None = None
    doors: tuple[str, ...] = ()
    action: str | None = None
    others: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", Kind(self.kind))

    @property
    def sealed(self) -> bool:
        """Whether open doors alone seal a drive's goal off (with them shut a path was found)."""
        return bool(self.doors)

    def is_(self, *kinds: Kind) -> bool:
        """Whether this failure is of one of `kinds`."""
        return self.kind in kinds

    def sealed_by(self, doors: tuple[str, ...]) -> Blocked:
        """This drive failure, naming the open doors that alone seal its goal off."""
        return Blocked(self.kind, obj=self.obj, doors=tuple(doors))

    def __str__(self) -> str:
        named = [v for v in (self.action, self.obj, self.relation, self.support, self.level, self.tool) if v]
        return "(" + ", ".join([self.kind.value] + named + list(self.others)
                               + (["sealed by " + ", ".join(self.doors)] if self.doors else [])) + ")"


class StepFailure(Exception):
    """A step that cannot be refined: why (`reason`), and what the search should block (`blocked`)."""

    def __init__(self, reason: str, blocked: Blocked):
        super().__init__(reason)
        if not isinstance(blocked, Blocked):
            raise TypeError(f"StepFailure needs a Blocked, got {blocked!r}")
        self.reason, self.blocked = reason, blocked
        self.drive = None       # a failed drive's (geo, goal base), for the sealed-door check (refine.move)

    @property
    def kind(self) -> Kind:
        return self.blocked.kind


def timeout() -> StepFailure:
    """The failure of a refinement that ran out of time."""
    return StepFailure("no time left within the refinement time limit", Blocked(Kind.TIMEOUT))
