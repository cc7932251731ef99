"""The geometric facts (g_*), each declared once: its roles, the hypothetical world it asks
about, and the oracle's questions that decide it.

A schema names a fact in its static conditions (tamp.actions.library); grounding leaves it
pending (lazy geometry) or asks it at once; `StaticFacts.holds` answers it by its
declaration's `ask` on the scene's state, and caches the answer. The hypothetical worlds are
built by StaticFacts (`put`, `opened`, `exists`, `without`, ...): see tamp.actions.statics for
why a fact stands for the states it does. Adding a fact: declare it here (or, from outside,
with `declare_fact`); nothing else in the statics, the grounding or the oracle wrappers names it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from tamp.actions.library import HAND
from tamp.geometry_oracle import FLOOR_LEVELS
from tamp.state import IN, ON

if TYPE_CHECKING:
    from tamp.actions.statics import StaticFacts


@dataclass(frozen=True)
class GeometricFact:
    """One geometric fact: `roles` names its arguments in order, `world` says which hypothetical
    state it is asked in, `ask(statics, *args)` decides it (asking the oracle)."""

    name: str
    roles: tuple[str, ...]
    world: str
    ask: Callable[..., bool]

    def __call__(self, statics: StaticFacts, args: tuple[str, ...]) -> bool:
        if len(args) != len(self.roles):
            raise ValueError(f"{self.name} takes {len(self.roles)} arguments {self.roles}, got {args}")
        return self.ask(statics, *args)


def _tool(t: str) -> str | None:
    return None if t == HAND else t


def _reach(rel: str) -> Callable[..., bool]:
    def ask(sf: StaticFacts, obj: str, s: str, lvl: str, t: str) -> bool:
        h = sf.put(sf.state, obj, rel, s)
        if rel == IN:
            h = sf.opened(h, s)
        return sf.reaches(h, obj, s, lvl, _tool(t))
    return ask


def _reach_c(sf: StaticFacts, obj: str, c: str, s: str, lvl: str, t: str) -> bool:
    rel = IN if sf.cat[c].has("container") else ON
    h = sf.opened(sf.put(sf.put(sf.state, c, ON, s), obj, rel, c), c)
    return sf.reaches(h, obj, c, lvl, _tool(t))


def _reach_c2(sf: StaticFacts, obj: str, c: str, b: str, f: str) -> bool:
    h = sf.put(sf.put(sf.put(sf.state, b, ON, f), c, ON, b), obj, ON, c)
    if sf.heavy(obj) and obj not in (f, b, c) and not sf.bare_in_scene(obj):
        # what rests on obj in h: what rested on it in the scene, less b and c (put elsewhere,
        # with what they carry); found from the scene's state, not by scanning h
        moved = {b, c, *sf.carried_in_scene(b), *sf.carried_in_scene(c)}
        h = sf.without(h, [n for n in sf.carried_in_scene(obj) if n not in moved])
    return sf.oracle.can_grasp(h, obj, f, None)


def _place(rel: str, name: str) -> Callable[..., bool]:
    def ask(sf: StaticFacts, obj: str, s: str, lvl: str) -> bool:
        h = sf.exists(sf.state, obj)
        h = h.replace(remove=[f for f in h.facts if f[0] in (ON, IN) and f[1] == obj])
        if rel == IN:
            h = sf.opened(h, s)
        return sf.places((name, obj, s, lvl), h, obj, rel, s, lvl)
    return ask


def _place_c(sf: StaticFacts, obj: str, c: str, s: str, lvl: str) -> bool:
    if obj == c:
        return False
    rel = IN if sf.cat[c].has("container") else ON
    h = sf.exists(sf.put(sf.state, c, ON, s), obj)
    h = h.replace(remove=[f for f in h.facts if f[0] in (ON, IN) and f[1] == obj])
    return sf.places(("g_place_c", obj, c, s, lvl), sf.opened(h, c), obj, rel, c, lvl)


def _press(sf: StaticFacts, x: str, lvl: str, t: str) -> bool:
    return sf.oracle.can_press(sf.state, x, lvl, _tool(t))


def _stick(sf: StaticFacts, obj: str, w: str, lvl: str) -> bool:
    return sf.oracle.can_place(sf.exists(sf.state, obj), obj, ON, w, lvl)


def _ramp(sf: StaticFacts, r: str, u: str) -> bool:
    return sf.oracle.can_set_ramp(sf.state, r, u)


def _ramp_clear(sf: StaticFacts, ramp: str, upper: str, b: str) -> bool:
    home = sf.home(b)
    takeable = (b,) in sf.table.get("holdable", set()) or (b,) in sf.table.get("pushable", set())
    if b == ramp or not takeable or home is None or home[1] not in FLOOR_LEVELS \
            or sf.holds(("g_ramp", ramp, upper)):
        return False
    # asked with `b` in place: the oracle also needs the floor room where move_aside sets it down
    return sf.oracle.can_set_ramp(sf.state, ramp, upper, aside=b)


def _grasp_clear(sf: StaticFacts, obj: str, level: str, b: str) -> bool:
    if (b, obj) not in sf.table.get("may_block", ()) or sf.home(obj) != (ON, level):
        return False
    st, orc = sf.state, sf.oracle
    if orc.can_grasp(st, obj, level, None):
        return False
    return orc.can_grasp(sf.without(st, [b] + sf.carried_in_scene(b)), obj, level, None)


FACTS: dict[str, GeometricFact] = {f.name: f for f in (
    GeometricFact("g_reach_on", ("obj", "support", "level", "tool"),
                  "obj on the support (at its scene pose or the action model's spot)", _reach(ON)),
    GeometricFact("g_reach_in", ("obj", "support", "level", "tool"),
                  "obj in the support, its door open", _reach(IN)),
    GeometricFact("g_reach_c", ("obj", "carrier", "support", "level", "tool"),
                  "the carrier on the support, obj on / in it (open)", _reach_c),
    GeometricFact("g_reach_c2", ("obj", "carrier", "base", "floor"),
                  "a stack of three on a floor level: base, carrier on it, obj on top", _reach_c2),
    GeometricFact("g_place_on", ("obj", "support", "level"),
                  "obj held (printed first if absent), set on the support", _place(ON, "g_place_on")),
    GeometricFact("g_place_in", ("obj", "support", "level"),
                  "obj held, set in the support (its door open)", _place(IN, "g_place_in")),
    GeometricFact("g_place_c", ("obj", "carrier", "support", "level"),
                  "the carrier on the support, obj held and set on / in it", _place_c),
    GeometricFact("g_press", ("switch", "level", "tool"), "the scene as it stands", _press),
    GeometricFact("g_stick", ("obj", "wall", "level"), "obj held (printed first if absent), laid on the wall",
                  _stick),
    GeometricFact("g_ramp", ("ramp", "upper"), "the scene as it stands: a free spot against the upper level",
                  _ramp),
    GeometricFact("g_ramp_clear", ("ramp", "upper", "aside"),
                  "no spot is free as the scene stands, one is once `aside` (on a floor level) is gone, "
                  "with floor room off it", _ramp_clear),
    GeometricFact("g_grasp_clear", ("obj", "floor", "blocker"),
                  "obj where the scene put it on the floor level: no grasp as the scene stands, one once "
                  "the blocker (with what it carries) is gone", _grasp_clear),
)}

# the names of the declared facts: a live view of FACTS, so a fact declared later (declare_fact)
# counts in the statics and the grounding too
GEOMETRIC = FACTS.keys()


def declare_fact(fact: GeometricFact) -> GeometricFact:
    """Declare a geometric fact outside this module (an extension's, a test's): from now on a
    schema's static condition on it is grounded and asked like any other. Refuses a name taken."""
    if not fact.name.startswith("g_"):
        raise ValueError(f"a geometric fact's name starts with 'g_', got {fact.name!r}")
    if fact.name in FACTS:
        raise ValueError(f"geometric fact {fact.name} is declared already")
    FACTS[fact.name] = fact
    return fact


def retract_fact(name: str) -> None:
    """Undo declare_fact (a test's own fact, once it is done)."""
    FACTS.pop(name)
