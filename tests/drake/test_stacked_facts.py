"""Geometric facts about stacked and crowded things (factory scenes 5, 7, 8), answered by Drake.

A heavy crate's pick requires nothing on it, so its grasp fact is asked with what is stacked on
it taken away; a place onto furniture crowded by movable things holds once the robot can take
them away, on the condition that it has (clear_first), or at a snug corner beside a thing no pick
can move; a ladder on the lower floor does not lift the robot over the upper level.
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from tamp.actions import ActionModel
from tamp.actions.statics import StaticFacts
from tamp.scenes import initial_state, load_scene
from tamp.state import HOLDING, ON, ROBOT_AT, ROBOT_ON

pytestmark = pytest.mark.drake


class RecordingOracle:
    """The Drake oracle, recording the state of every grasp / place question (answers are Drake's)."""

    def __init__(self, inner: DrakeOracle):
        self.inner, self.asked = inner, []

    def can_grasp(self, state, obj, level, tool):
        self.asked.append(("grasp", obj, level, state))
        return self.inner.can_grasp(state, obj, level, tool)

    def can_place(self, state, obj, relation, support, level):
        self.asked.append(("place", obj, level, state))
        return self.inner.can_place(state, obj, relation, support, level)

    def __getattr__(self, name):
        return getattr(self.inner, name)


def _facts(domain: str, number: int):
    scene = load_scene(domain, number)
    state = initial_state(scene)
    oracle = RecordingOracle(DrakeOracle(scene, cache=False))
    return state, oracle, StaticFacts(state, oracle)


def test_a_stacked_crate_is_grasped_as_its_pick_requires_it_clear():
    # factory/7: peach on red on green on the floor; every posture at red's rim touches peach
    state, oracle, facts = _facts("factory", 7)
    assert state.holds(ON, "crate_peach", "crate_red") and state.holds(ON, "crate_red", "crate_green")
    assert not oracle.inner.can_grasp(state, "crate_red", "floor", None)        # the truth with peach there
    assert facts.holds(("g_reach_c", "crate_red", "crate_green", "floor", "floor", "hand"))
    asked = [s for k, o, _, s in oracle.asked if k == "grasp" and o == "crate_red"]
    assert asked and all("crate_peach" not in s.poses and not any("crate_peach" in f for f in s.facts)
                         for s in asked)


def test_a_ladder_on_the_lower_floor_does_not_raise_the_base_over_the_upper_level():
    scene = load_scene("factory", 8)
    state, oracle = initial_state(scene), DrakeOracle(scene, cache=False)
    lvl = oracle.level(state, "ladder")
    allowed = oracle.base_region(lvl)
    up = state.poses["upper_floor"]
    assert lvl.z == pytest.approx(1.5) and not allowed(up.x, up.y) and allowed(6.0, 5.0)
    # crate_peach in the middle of the platform up there: no grasp from the ladder below it
    assert not oracle.can_grasp(state, "crate_peach", "ladder", None)


def test_a_place_beside_a_thing_no_pick_can_move_stays_false(monkeypatch):
    # factory/8: peach fills the platform's middle (0.475 m strips left for a 0.45 m crate) and no
    # level's IK grasps it there, so the spot it takes is never free. Without the snug corners
    # (grasps.corner_spots, the last resort) no spot is free beside it:
    from drake_scenes import grasps as gr
    monkeypatch.setattr(gr, "corner_spots", lambda *a, **k: [])
    state, oracle, facts = _facts("factory", 8)
    atom = ("g_place_on", "crate_green", "platform", "upper_floor")
    assert not facts.holds(atom)
    assert atom not in facts.clear_first
    assert not facts.removable("crate_peach", "upper_floor")
    # with peach gone the same place holds: the "no" comes from peach alone
    assert oracle.inner.can_place(facts.without(state, ["crate_peach"]).replace(
        remove=[f for f in state.facts if f[0] == ON and f[1] == "crate_green"]),
        "crate_green", "on", "platform", "upper_floor")


def test_a_snug_corner_beside_a_thing_no_pick_can_move_makes_the_place_hold():
    # the same place with the corners: it holds as the scene stands (nothing to take away first)
    state, oracle, facts = _facts("factory", 8)
    atom = ("g_place_on", "crate_green", "platform", "upper_floor")
    assert facts.holds(atom) and atom not in facts.clear_first


def test_a_crowded_place_holds_once_a_movable_neighbour_is_gone_and_only_there():
    # factory/5: the paper and the toolbox leave no spot for the 0.49 x 0.38 m tray on the assembly station
    state, oracle, facts = _facts("factory", 5)
    atom = ("g_place_on", "tray", "assembly_station", "floor")
    h = state.replace(remove=[f for f in state.facts if f[0] == ON and f[1] == "tray"])
    assert not oracle.inner.can_place(h, "tray", "on", "assembly_station", "floor")
    assert facts.holds(atom)
    need = facts.clear_first[atom]
    assert len(need) == 1 and next(iter(need)) in {(ON, "paper", "assembly_station"), (ON, "toolbox", "assembly_station")}
    model = ActionModel(state, oracle, lazy_geometry=True, statics=facts)
    op = next(o for o in model.operators if o.name == "place_on" and o.args == ("tray", "assembly_station", "floor"))
    holding = frozenset(f for f in state.facts if f[0] not in (ROBOT_AT, ROBOT_ON) and f[1] != "tray") | {
        (HOLDING, "tray"), (ROBOT_AT, "assembly_station"), (ROBOT_ON, "floor")}
    assert op not in model.applicable(holding)
    assert op in model.applicable(holding - need)


def test_a_place_out_of_reach_anyway_asks_nothing_about_the_neighbours():
    state, oracle, facts = _facts("factory", 5)
    # the assembly station stands on the lower floor: nothing reaches it from the upper level
    assert not facts.holds(("g_place_on", "part_1", "assembly_station", "upper_floor"))
    assert [k for k, *_ in oracle.asked] == ["place", "place"]
