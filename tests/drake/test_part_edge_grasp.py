"""A factory part's grasp, and the pre-grasp and the retreat that count the part (refine.manip).

The parts are 0.1 m cubes, taken between the fingers (13 cm apart) with 1.5 cm to spare on each side.
They were 0.15 m square: wider than the fingers close around, taken by an edge grasp with one finger
6 cm inside the part, which the validator let pass (it does not check the gripper against what it
holds). The tests below come from then and still hold. factory/6: backed off 8 cm with the part ignored by IK, the
tilted hand kept a fingertip in the part's top, no pre-grasp posture was free and the arm motion
aimed at the grasp itself ('goal configuration is invalid'); the oracle's approach check counts the
object, the refiner now does too (`_back_off`, a second pass). factory/4: the retreat after setting
part_3 down ended with a finger in it ('the robot still touches something at the end'), at every
base (`_retreat_pose`).
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from _plans import refine_steps  # tests/drake is on sys.path (rootdir-relative import mode)
from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from tamp.scenes import load_scene

pytestmark = pytest.mark.drake


def _refine(number: int, steps):
    return refine_steps(load_scene("factory", number), steps)


def test_a_part_is_held_between_the_fingers_not_through_it():
    from drake_scenes.world import build_world
    from tamp.scenes import initial_state

    scene = load_scene("factory", 6)
    state = initial_state(scene)
    world = build_world(scene)
    ctx = world.new_context()
    insp = world.query_object(ctx).inspector()
    for part in ("part_1", "part_2", "part_3"):
        ans = DrakeOracle(scene).grasp(state, part, "floor")
        assert ans.ok and ans.solution.target == "top", part
        world.set_robot(ans.solution.q9, ans.solution.level_z, ctx)
        ids = set(world.geometry_ids[part])
        robot = set(world.robot_geometry_ids)
        # a finger may rest against the part (the target's slack), not go into it (was 6 cm)
        deep = [(insp.GetName(p.id_A), insp.GetName(p.id_B), p.depth)
                for p in world.query_object(ctx).ComputePointPairPenetration()
                if {p.id_A, p.id_B} & ids and {p.id_A, p.id_B} & robot and p.depth > 0.005]
        assert deep == [], (part, deep)


def test_middle_part_is_picked_from_the_row_factory_6():
    r = _refine(6, (("move_to", "assembly_station", "floor"), ("pick_from", "part_2", "assembly_station", "floor")))
    # before: "no arm path within the time limit (goal configuration is invalid)"
    assert isinstance(r, RefinedPlan), str(r)
    pick = r.steps[1]
    assert [s.kind for s in pick.segments][:2] == ["arm", "approach"]   # a pre-grasp, then straight in


# the first 25 steps of the search's first proposal for factory/4 assemble_parts
FACTORY_4_PARTS = (
    ("move_to", "table", "floor"),
    ("pick_from", "part_1", "table", "floor"),
    ("move_to", "assembly_station", "floor"),
    ("place_on", "part_1", "assembly_station", "floor"),
    ("move_to_object", "ramp", "floor"),
    ("place_ramp", "ramp", "floor", "upper_floor"),
    ("drive_up", "ramp", "floor", "upper_floor"),
    ("move_to_object", "welder", "upper_floor"),
    ("pick_up", "welder", "upper_floor"),
    ("move_to_ramp_top", "ramp", "upper_floor"),
    ("drive_down_holding", "ramp", "floor", "upper_floor", "welder"),
    ("move_to", "assembly_station", "floor"),
    ("weld", "part_1", "assembly_station", "floor", "welder"),
    ("place_on", "welder", "assembly_station", "floor"),
    ("move_to", "table", "floor"),
    ("pick_from", "part_2", "table", "floor"),
    ("move_to", "assembly_station", "floor"),
    ("place_on", "part_2", "assembly_station", "floor"),
    ("pick_from", "welder", "assembly_station", "floor"),
    ("weld", "part_2", "assembly_station", "floor", "welder"),
    ("place_on", "welder", "assembly_station", "floor"),
    ("move_to", "table", "floor"),
    ("pick_from", "part_3", "table", "floor"),
    ("move_to", "assembly_station", "floor"),
    ("place_on", "part_3", "assembly_station", "floor"),
)


@pytest.mark.slow
def test_part_set_down_by_the_welder_is_let_go_cleanly_factory_4():
    r = _refine(4, FACTORY_4_PARTS)
    # before: "the robot still touches something at the end of place_on(part_3, assembly_station, floor)"
    assert isinstance(r, RefinedPlan), str(r)
