"""Which arguments of a step it uses as tools: what it climbs, operates, applies, drives up, or
carries things on or in. Moving an object by itself (a pick, a place, a drop, a push) does not
use it: picking up the mop and putting it down again is not a plan with the mop.

The tool table (planners.tool_use) and the planner's `require` option rest on this one definition.
"""

from __future__ import annotations

from collections.abc import Iterable

# Driving to a place names it, but does not use it.
MOVE_SCHEMAS = frozenset({"move_to", "move_out", "move_to_object", "move_to_lift", "move_to_lift_gate",
                          "move_to_ramp_top"})
# steps that only set things down or aside: drop(o, x, f) leaves o where the robot stands, at x;
# the pushes and the ramp's placing move their objects into position for a later step that uses them
RELOCATIONS = frozenset({"drop", "drop_climbable", "push_to", "push_to_object", "move_aside", "push_aside", "place_ramp",
                         "place_ramp_clear"})
# pick_* / place_*: the first argument is what moves; a carrier or support it comes from or goes onto is used
TRANSFER_PREFIXES = ("pick_", "place_")
USED = "used"        # the symbolic mark ("used", x) that a required object x has been used


def step_uses(action: str, args: Iterable[str]) -> tuple[str, ...]:
    """The arguments a step uses (see the module docstring)."""
    args = tuple(args)
    if action in MOVE_SCHEMAS or action in RELOCATIONS:
        return ()
    if action.startswith(TRANSFER_PREFIXES):
        return args[1:]
    return args


__all__ = ["MOVE_SCHEMAS", "RELOCATIONS", "TRANSFER_PREFIXES", "USED", "step_uses"]
