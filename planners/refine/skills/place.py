"""Places: the held object set down at the oracle's spot as it is really held (other free spots
on / in the support where that one is taken), on the floor by something (drop), or stuck flat
on a wall; a heavy object that the travel posture cannot bring in is placed from a stand-off."""

from __future__ import annotations

from planners.blocked import Blocked, Kind
from planners.refine.skills.base import Roles, Skill
from tamp.state import IN, ON


def _place(ref, s, a):
    if ref.scene.catalogue[a.target].has("heavy"):
        return ref.tools.heavy_place(s.index, s.step, s.sym, s.sym_after, s.geo)
    return ref.manip.manipulate(s.index, s.step, s.sym, s.sym_after, s.geo)


def _drop_answer(cx, st, obj, near, level):
    from planners.refine.placing import drop_answer   # (imports pydrake: loaded on first use)
    return drop_answer(cx, st, obj, near, level)


def _manipulate(ref, s, a):
    return ref.manip.manipulate(s.index, s.step, s.sym, s.sym_after, s.geo)


def _on_support(name: str, relation: str, schemas: dict[str, Roles], bin_drop: bool = False) -> Skill:
    return Skill(name, "place", schemas, run=_place, relation=relation, bin_drop=bin_drop,
                 ask=lambda cx, st, a, level: cx.oracle.place(st, a.target, relation, a.support, level),
                 blocks=lambda a, level: Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=relation,
                                                 support=a.support, level=level),
                 why=lambda a, level: f"IK found no place pose for {a.target} {relation} {a.support} from level {level}")


PLACE_ON = _on_support("place on", ON, {"place_on": Roles("o", "s"), "place_on_carrier": Roles("o", "c"),
                                        "place_on_carrier_on_floor": Roles("o", "c"),
                                        "place_heavy_on_carrier": Roles("o", "c")})
PLACE_IN = _on_support("place inside", IN, {"place_inside": Roles("o", "s"), "place_in_carrier": Roles("o", "c"),
                                            "place_in_carrier_on_floor": Roles("o", "c")})
# a bin is deeper than the arm reaches into: the object is let go above its rim and falls to its spot
PLACE_IN_BIN = _on_support("place in bin", IN, {"place_in_bin": Roles("o", "s")}, bin_drop=True)

DROP = Skill("drop", "place", {"drop": Roles("o", "x"), "drop_climbable": Roles("o", "x")}, run=_manipulate, floor_spot=True,
             ask=lambda cx, st, a, level: _drop_answer(cx, st, a.target, a.support, level),
             blocks=lambda a, level: Blocked(Kind.CANNOT_DROP, obj=a.target, support=a.support),
             why=lambda a, level: f"no free spot by {a.support} to put {a.target} down")

# glued flat on the wall where the hand lets go
STICK = Skill("stick", "place", {"stick": Roles("o", "w")}, run=_manipulate, wall=True,
              ask=lambda cx, st, a, level: cx.oracle.place(st, a.target, ON, a.support, level),
              blocks=lambda a, level: Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=ON, support=a.support,
                                              level=level),
              why=lambda a, level: f"IK cannot put {a.target} on {a.support} from level {level}")

SKILLS = (PLACE_ON, PLACE_IN, PLACE_IN_BIN, DROP, STICK)
