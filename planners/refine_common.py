"""Shared pieces of motion refinement: action families, constants, the step failure, cache and statistics."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from drake_scenes import robot_model as rm
from drake_scenes.grasps import APPROACH  # noqa: F401  (m: pre-grasp / pre-press back-off along the tool axis)
from planners.blocked import Blocked, Kind, StepFailure  # noqa: F401  (re-exported)
from planners.routes import RouteBook
from tamp.state import IN, ON, Pose, State

LIFT = 0.06              # m: lift after a grasp, descent before a release
LIFT_CONTACT = 0.2       # the first 20 % (1.2 cm) of a lift-off touches the support
CLIMB_SPEED = 0.2        # m/s of base height change (climbing, lift, ramp)
DOOR_SECONDS = 1.5       # a door swing
OPERATE_SECONDS = 1.0    # a tool at work on its target (scrub, glue, weld...) with the arm still
PER_MOTION_LIMIT = 2.0   # s cap of one OMPL query (a free path takes 30-500 ms; one not found in 2 s seldom exists)
ROADMAP_AFTER = 2        # grow a roadmap for a world state from its second base query on
PARK = Pose(-50.0, -50.0, -50.0, 0.0)  # consumed objects (fuel) leave the world
SPEEDS = (rm.BASE_MAX_SPEED, rm.BASE_MAX_YAW_RATE, rm.ARM_MAX_JOINT_SPEED)

MOVES = {"move_to", "move_out", "move_to_object", "move_to_lift", "move_to_raised_lift", "move_to_ramp_top",
         "move_to_lift_gate"}
PLACES = {"place_on": ON, "place_inside": IN, "place_in_bin": IN, "place_on_carrier": ON, "place_in_carrier": IN,
          "place_on_carrier_on_floor": ON, "place_in_carrier_on_floor": IN, "place_heavy_on_carrier": ON}
WALL_PLACES = {"stick", "hold_against"}
PRESSES = {"switch_off", "switch_on", "switch_off_with", "switch_on_with", "switch_on_engine", "switch_off_engine"}
OPERATES = {"clean", "clean_on_floor", "apply", "apply_on_floor", "cut", "cut_on_floor", "weld", "paint", "pull_with"}
FUELS = {"fuel", "fuel_wood"}   # the held fuel's far end over the generator, then consumed (refine_tools)
INSERTS = {"insert_nail", "insert_screw"}      # a fastener placed at the board (refine_tools)
TOOL_WORK = {"drive", "drill"}                 # a held tool's far end at the target (refine_tools)
RAMP_PLACES = {"place_ramp", "place_ramp_clear"}   # the ramp pushed against the upper level (refine_tools)
DOORS = {"open", "close"}
# move_aside: off a ramp's spot, push_aside: off a floor grasp's stand (refine_tools)
PUSHES = {"push_to", "push_to_object", "move_aside", "push_aside"}
LEVELS = {"climb_up", "climb_down", "board_lift", "board_raised_lift", "leave_lift", "leave_raised_lift",
          "drive_up", "drive_down", "drive_up_holding", "drive_down_holding", "lift_up", "lift_down"}


def posed(sym: State, geo) -> State:
    """The symbolic state with every pose the geometric state `geo` has (where things now rest)."""
    return sym.replace(poses=geo.poses)


def family(action: str) -> str:
    """The refiner family of a schema name ('unsupported' for actions without a refiner yet)."""
    if action in MOVES:
        return "move"
    if action.startswith("pick"):
        return "pick"
    if action in PLACES or action == "drop" or action in WALL_PLACES or action in INSERTS:
        return "place"
    if action in PRESSES:
        return "press"
    if action in OPERATES or action in TOOL_WORK:
        return "operate"
    if action in DOORS:
        return "door"
    if action in PUSHES:
        return "push"
    if action in LEVELS:
        return "level"
    if action in RAMP_PLACES:
        return "ramp"
    if action in FUELS:
        return "fuel"
    if action == "print":
        return "print"     # the printer makes an absent object (refine_print)
    return "unsupported"


def works_with_tip(fam: str, name: str, args: Sequence[str], holding: bool) -> bool:
    """Whether a step of family `fam` works with the far end of the held tool (an operate, a
    stick's pull, or a press with a reach extender) rather than with the fingertips."""
    if not holding:
        return False
    return fam == "operate" or (fam == "press" and len(args) > 2)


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

