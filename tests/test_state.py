"""Relations of the initial states built from the shipped scenes, and State semantics."""

from __future__ import annotations

import dataclasses
import itertools

import pytest

from tamp.scenes import initial_state, load_scene, near_facts
from tamp.state import (ABSENT, HOLDING, IN, NEAR, NEAR_GAP, ON, ROBOT_AT, ROBOT_ON, UP, Pose,
                        State)


def state(domain: str, n: int) -> State:
    return initial_state(load_scene(domain, n))


@pytest.fixture(scope="module")
def home1() -> State:
    return state("home", 1)


# ---- home/1 -------------------------------------------------------------------

def test_home1_supports(home1):
    assert home1.holds(ON, "milk", "fridge")
    assert not home1.holds(IN, "milk", "fridge")
    for fruit in ("apple", "orange", "banana"):
        assert home1.support_of(fruit) == (ON, "table_small")
    assert home1.supported_by("table_small") == ["apple", "banana", "glue", "orange", "paper"]
    assert home1.holds(ON, "fridge", "floor")


def test_home1_object_states(home1):
    assert home1.holds("switched_on", "light_switch")
    assert home1.holds("dirty", "dirt")
    assert not any(home1.matching("open"))  # fridge, cupboard and door start closed


def test_home1_robot(home1):
    assert home1.robot_at() == "start" and home1.holds(ROBOT_AT, "start")
    assert home1.robot_on() == "floor" and home1.holds(ROBOT_ON, "floor")
    assert home1.held() is None and not any(home1.matching(HOLDING))


def test_home1_near_on_the_floor(home1):
    # cube_red [2.0, 6.0] and cube_green [2.3, 6.2] are 0.125 m apart; box [4.5, 6.5] is far
    assert home1.holds(NEAR, "cube_red", "cube_green") and home1.holds(NEAR, "cube_green", "cube_red")
    assert home1.holds(NEAR, "stick", "big_tray")
    assert not home1.holds(NEAR, "cube_red", "box")
    assert not home1.holds(NEAR, "stool", "fridge")   # 0.83 m apart
    assert not home1.holds(NEAR, "box", "cupboard")   # the cubes goal must move it
    # objects on furniture are never Near floor objects
    assert not any(home1.matching(NEAR, "milk"))


@pytest.mark.parametrize("domain,n", [("home", 1), ("home", 6), ("factory", 1), ("factory", 5)])
def test_near_is_exactly_the_footprint_gap_rule(domain, n):
    s = state(domain, n)
    sc = load_scene(domain, n)
    near = {f for f in s.facts if f[0] == NEAR}
    assert near == near_facts(sc)
    for level in ("floor", "upper_floor"):
        names = sorted(o for o, (_, sup, _) in sc.supports.items() if sup == level)
        for a, b in itertools.combinations(names, 2):
            close = s.footprint(a).gap(s.footprint(b)) <= NEAR_GAP
            assert s.holds(NEAR, a, b) == close == s.holds(NEAR, b, a), (a, b)


def test_poses_follow_supports(home1):
    cat = home1.catalogue
    assert home1.pose("milk").z == pytest.approx(cat["fridge"].size[2])
    assert home1.pose("apple").z == pytest.approx(cat["table_small"].size[2])
    assert home1.pose("cube_red") == Pose(2.0, 6.0, 0.0, 0.0)


# ---- absent objects and other scenes ------------------------------------------

def test_absent_printable_objects_are_facts():
    s = state("factory", 6)  # no hammer, no screw
    assert s.holds(ABSENT, "hammer") and s.holds(ABSENT, "screw")
    assert "hammer" in s.objects and "hammer" not in s.poses
    assert s.support_of("hammer") is None
    assert not s.holds(ABSENT, "nail") and s.support_of("nail") == (IN, "toolbox")


def test_absent_non_printable_objects_vanish():
    s = state("factory", 10)  # no trolley (not printable), no hammer (printable)
    assert "trolley" not in s.objects and not s.holds(ABSENT, "trolley")
    assert s.holds(ABSENT, "hammer")
    h = state("home", 2)      # no tray
    assert "tray" not in h.objects and not any(h.matching(ABSENT))


def test_scene_without_absent_objects_has_no_absent_facts():
    assert not any(state("factory", 1).matching(ABSENT))


def test_lift_up_where_the_scene_says_so():
    assert state("factory", 3).holds(UP, "lift")
    assert not state("factory", 1).holds(UP, "lift")
    up, down = load_scene("factory", 3), load_scene("factory", 1)
    assert up.surface("lift").z == pytest.approx(down.surface("lift").z + 1.0)


def test_switch_height_varies():
    assert state("home", 2).pose("light_switch").z == 0.5
    assert state("home", 3).pose("light_switch").z == 1.2


def test_carried_with_tray_holding_fruit():
    s = state("home", 10)
    assert s.holds(ON, "apple", "tray_2") and s.holds(ON, "tray_2", "table_big")
    assert s.carried_with("tray_2") == ["apple"]
    assert "apple" in s.carried_with("table_big") and "tray_2" in s.carried_with("table_big")
    assert s.carried_with("apple") == []
    assert s.pose("apple").z == pytest.approx(s.pose("tray_2").z + 0.01)  # on the tray's base


def test_carried_with_stacked_crates_and_toolbox():
    s = state("factory", 7)
    assert s.carried_with("crate_green") == ["crate_peach", "crate_red"]
    assert s.carried_with("crate_red") == ["crate_peach"]
    assert s.pose("crate_peach").z == pytest.approx(0.8)
    t = state("factory", 1)
    assert t.carried_with("toolbox") == ["nail", "screw", "screwdriver"]


def test_upper_level_objects_stand_on_it():
    s = state("factory", 5)
    for crate in ("crate_green", "crate_red", "crate_peach"):
        assert s.holds(ON, crate, "upper_floor")
        assert s.pose(crate).z == pytest.approx(1.0)
    assert s.holds(ON, "worktable", "upper_floor")


def test_goal_objects_not_on_worktable_initially():
    for n in range(1, 11):
        s = state("factory", n)
        assert not any(s.holds(ON, t, "worktable") for t in ("screwdriver", "drill", "welder"))


# ---- State semantics ----------------------------------------------------------

def test_equality_and_hash_ignore_poses(home1):
    moved = home1.replace(poses={"milk": Pose(1.0, 1.0, 0.0)})
    assert moved == home1 and hash(moved) == hash(home1)
    assert moved.pose("milk") == Pose(1.0, 1.0, 0.0)
    assert home1.pose("milk") != moved.pose("milk")       # the original is untouched
    assert len({home1, moved}) == 1


def test_equality_depends_on_facts(home1):
    other = home1.replace(remove=[(ON, "milk", "fridge")], add=[(HOLDING, "milk")])
    assert other != home1
    assert other.held() == "milk" and other.support_of("milk") is None
    assert home1.support_of("milk") == (ON, "fridge")


def test_replace_removes_then_adds(home1):
    f = (ON, "milk", "fridge")
    both = home1.replace(add=[f], remove=[f])
    assert both.holds(*f)                                  # removal first, then addition
    gone = home1.replace(remove=[f, ("no", "such", "fact")])
    assert not gone.holds(*f) and gone.facts == home1.facts - {f}
    assert home1.replace() == home1
    assert home1.replace().poses == home1.poses


def test_replace_keeps_metadata_and_may_change_objects(home1):
    s = home1.replace(objects=("milk",))
    assert s.objects == ("milk",) and home1.objects != ("milk",)
    assert s.domain == home1.domain and s.scene == home1.scene == "home/1"
    assert s.catalogue is home1.catalogue


def test_state_is_immutable(home1):
    with pytest.raises(dataclasses.FrozenInstanceError):
        home1.facts = frozenset()  # type: ignore[misc]
    with pytest.raises(TypeError):
        home1.poses["milk"] = Pose(0, 0, 0)  # type: ignore[index]


def test_matching_with_wildcards(home1):
    on_table = {f[1] for f in home1.matching(ON, None, "table_small")}
    assert on_table == set(home1.supported_by("table_small"))
    assert set(home1.matching(ON, "milk")) == {(ON, "milk", "fridge")}
    assert ((ON, "milk", "fridge") in home1) and home1.holds(ON, "milk", "fridge")


def test_describe_is_sorted_and_readable(home1):
    d = home1.describe()
    assert d == sorted(d) and "on(milk, fridge)" in d and "robot_at(start)" in d
