"""Facts that follow from the geometry (issue 4): answered by DrakeOracle on the real scenes."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from tamp.geometry_oracle import GeometricOracle
from tamp.scenes import initial_state, load_scene
from tamp.state import ON, Pose

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def home():
    scene = load_scene("home", 1)
    return DrakeOracle(scene, cache=False), initial_state(scene)


@pytest.fixture(scope="module")
def factory():
    scene = load_scene("factory", 1)
    return DrakeOracle(scene, cache=False), initial_state(scene)


def test_implements_the_protocol(home):
    assert isinstance(home[0], GeometricOracle)


def test_milk_on_fridge_is_out_of_reach_from_the_floor(home):
    oracle, state = home
    assert state.holds(ON, "milk", "fridge")
    assert not oracle.can_grasp(state, "milk", "floor", None)


def test_milk_on_fridge_is_reachable_from_the_stool(home):
    oracle, state = home
    ans = oracle.grasp(state, "milk", "stool", None)
    assert ans.ok and ans.solution.level_z == pytest.approx(0.4)


def _far_side_of_big_table(state):
    # table_big spans x 5.78..6.98 against the east wall: put a cube at its far (east) edge.
    return state.replace(remove=[(ON, "cube_red", "floor")], add=[(ON, "cube_red", "table_big")],
                         poses={"cube_red": Pose(6.85, 5.2, 0.72, 0.0)})


def test_far_side_of_big_table_needs_the_stick(home):
    oracle, state = home
    far = _far_side_of_big_table(state)
    assert not oracle.can_grasp(far, "cube_red", "floor", None)
    ans = oracle.grasp(far, "cube_red", "floor", "stick")
    assert ans.ok and ans.solution.target == "stick_tip"


def test_near_objects_are_reachable_and_the_solution_is_collision_free(home):
    oracle, state = home
    ans = oracle.grasp(state, "apple", "floor", None)
    assert ans.ok
    _, ik = oracle._ik(state)
    ik.ignore(oracle._ids(oracle._ik(state)[0], ("apple",)))
    try:
        assert not ik.colliding(ans.solution.q9, ans.solution.level_z)
    finally:
        ik.ignore(())


def test_top_of_long_shelf_needs_the_ladder(factory):
    oracle, state = factory
    top = state.replace(poses={"coal": Pose(0.5, 5.0, 2.4, 0.0)})  # on the 2.4 m top
    assert not oracle.can_grasp(top, "coal", "floor", None)
    assert not oracle.can_grasp(top, "coal", "stool", None)
    assert oracle.can_grasp(top, "coal", "ladder", None)


def test_upper_level_objects_need_the_upper_level(factory):
    oracle, state = factory
    for obj in ("gasoline", "wood_cutter"):  # on the upper floor; on the worktable up there
        assert not oracle.can_grasp(state, obj, "floor", None), obj
        assert oracle.can_grasp(state, obj, "upper_floor", None), obj


def test_placing_inside_the_open_fridge(home):
    oracle, state = home
    ans = oracle.place(state.replace(add=[("open", "fridge")]), "milk", "in", "fridge", "floor")
    assert ans.ok and ans.place_pose is not None


def test_an_absent_printable_object_is_answered_not_raised():
    """factory/3 has no screwdriver (the 3-D printer would make it): no Drake body, so every
    question about it is a plain 'no' (the planner then says no plan), never an exception."""
    sc = load_scene("factory", 3)
    st = initial_state(sc)
    orc = DrakeOracle(sc)
    assert "screwdriver" in sc.absent
    assert orc.can_place(st, "screwdriver", ON, "worktable", "upper_floor") is False
    assert orc.can_grasp(st, "screwdriver", "floor", None) is False


def test_bases_stand_in_the_room_or_its_outside_area_not_behind_the_walls(home):
    orc, _ = home
    assert orc.on_floor(3.0, 5.0)                # in the room
    assert orc.on_floor(6.0, 10.6)               # in the area outside the door, by the dumpster
    assert not orc.on_floor(4.8, 11.5)           # beside that area, behind the north wall
    assert not orc.on_floor(8.0, 5.0)            # off the floor
