"""Instruments a goal names: "tape the poster to the wall", "clean the dirt with the mop".

A goal that names its instrument requires it (`Goal.requires`): the plan must act on that object,
and the planner keeps out the objects that could serve in its place (its *substitutes*: the other
objects present with the same role, e.g. glue for tape). A goal that names none leaves the choice
of tools to the planner.

An instrument is named two ways:

- a verb that is an object of the domain (`VERB_TOOLS`): "tape", "glue", "nail", "screw",
  "hammer", "mop", "vacuum", "hoover" — only where the domain has that object (there is no nail
  at home, so "nail the poster to the wall" there is just "stick");
- "with X" / "using X", where X is an object that can serve as an instrument (`can_serve`).

Pure catalogue logic: nothing here asks the geometry.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from tamp.catalogue import Catalogue, ObjectType
from tamp.errors import GoalError

# A verb (its lemma, or the adjective a state takes) -> the object it names as the instrument.
VERB_TOOLS: dict[str, str] = {
    "tape": "tape", "taped": "tape",
    "glue": "glue", "glued": "glue",
    "nail": "nail",
    "screw": "screw",
    "hammer": "hammer",
    "mop": "mop",
    "vacuum": "vacuum", "hoover": "vacuum",
}


def _carrier(o: ObjectType) -> bool:
    return o.tool and o.has("movable") and not o.has("climbable") and (
        o.has("surface") or o.has("container") or o.has("carrier"))


# What an instrument does; objects sharing a role can serve in each other's place.
ROLES: dict[str, Callable[[ObjectType], bool]] = {
    "adhesive": lambda o: o.has("applicable"),
    "climbing aid": lambda o: o.has("climbable"),
    "reach extender": lambda o: o.has("reach_extender"),
    "cleaner": lambda o: o.has("cleaner"),
    "driver": lambda o: o.has("nail_driver") or o.has("screw_driver"),
    "fastener": lambda o: o.has("drivable"),
    "fuel": lambda o: o.has("fuel") or o.has("cuttable"),
    "way up": lambda o: o.has("liftable") or o.has("ramp"),
    "carrier": _carrier,
}


def roles(cat: Catalogue, name: str) -> tuple[str, ...]:
    """The roles (ROLES) object `name` can fill, in ROLES order."""
    o = cat[name]
    return tuple(r for r, test in ROLES.items() if test(o))


def can_serve(cat: Catalogue, name: str) -> bool:
    """Whether `name` can be a goal's instrument: a catalogue tool or an object with a role."""
    return cat[name].tool or bool(roles(cat, name))


def verb_tool(cat: Catalogue, verb: str) -> str | None:
    """The object a goal verb names as its instrument in this domain ("tape" -> tape), or None."""
    name = VERB_TOOLS.get(verb)
    return name if name is not None and name in cat.objects else None


def substitutes(cat: Catalogue, name: str, present: Iterable[str], keep: Iterable[str] = ()) -> frozenset[str]:
    """The objects in `present` that could serve in place of instrument `name` (sharing one of its
    roles), other than `name` itself and the objects in `keep` (the goal's own objects)."""
    mine = set(roles(cat, name))
    if not mine:
        return frozenset()
    skip = set(keep) | {name}
    return frozenset(n for n in present if n in cat.objects and n not in skip
                     and mine.intersection(roles(cat, n)))


def tools_present(cat: Catalogue, present: Iterable[str]) -> list[str]:
    """The objects in `present` that can serve as instruments, in catalogue order."""
    here = set(present)
    return [n for n in cat.objects if n in here and can_serve(cat, n)]


def check_required(cat: Catalogue, name: str, present: Iterable[str], where: str, said: str = "") -> None:
    """Raise GoalError unless `name` is an instrument present in the scene `where`.

    `said` tells how the goal names it ("the verb 'tape'", "'with the stool'") for the message. The
    error names the object, what could serve in its place here, and the tools present.
    """
    present = tuple(present)
    word = f" ({said})" if said else ""
    if name not in cat.objects:
        raise GoalError(f"the goal asks for '{name}', which is no object of domain '{cat.domain}'; "
                        f"tools: {', '.join(tools_present(cat, cat.objects))}")
    if not can_serve(cat, name):
        raise GoalError(f"the goal asks to use {name}{word} as a tool, but {name} is no tool; tools present in "
                        f"{where}: {', '.join(tools_present(cat, present)) or 'none'}")
    if name not in present:
        instead = sorted(substitutes(cat, name, present))
        raise GoalError(f"the goal asks for {name}{word}, which is absent from {where}"
                        + (f"; could serve instead: {', '.join(instead)}" if instead else "")
                        + f"; tools present: {', '.join(tools_present(cat, present)) or 'none'}"
                        + " (leave the tool out of the goal to let the planner choose)")


__all__ = ["ROLES", "VERB_TOOLS", "can_serve", "check_required", "roles", "substitutes", "tools_present",
           "verb_tool"]
