"""home/4's fridge front, which its open door seals off with the box and the couch beside it: the
drive in names the door, and the milk set down before the door opens keeps clear of its swing."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from planners.blocked import Blocked, Kind
from planners.motion_plan import RefinedPlan, RefinementFailure
from planners.refine import RefinementCache, refine_plan
from tamp.plan import Plan, Step
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake

# the fridge opened first, the banana fetched: the door's end leaves 0.675 m to the box and the
# couch 0.70 m, too narrow for the robot with the banana in its pre-place posture
OPEN_FIRST = [("move_to", ("fridge", "floor")), ("open", ("fridge", "floor")), ("move_to", ("table_big", "floor")),
              ("pick_from", ("banana", "table_big", "floor")), ("move_to", ("fridge", "floor")),
              ("place_inside", ("banana", "fridge", "floor"))]


@pytest.mark.slow
def test_the_drive_back_names_the_open_fridge_door_that_seals_it_off():
    scene = load_scene("home", 4)
    plan = Plan(tuple(Step(a, args, 1.0) for a, args in OPEN_FIRST), scene.domain, scene.name, "")
    r = refine_plan(scene, plan, seed=0, time_limit=240, cache=RefinementCache(), simplify=False, validate=False)
    assert isinstance(r, RefinementFailure), "the robot drove into the sealed front of the fridge"
    assert r.step_index == 4
    assert r.blocked.kind is Kind.NO_PATH and r.blocked.obj == "fridge" and r.blocked.doors == ("fridge",), r.reason


# the plan the search proposes once that drive is blocked: the milk set down by the fridge, the
# fridge opened, the milk picked up again and put in (seed 1 sets it down from south of the door)
SET_DOWN_FIRST = [("move_to_object", ("chair", "floor")), ("pick_up", ("chair", "floor")),
                  ("move_to", ("cupboard", "floor")), ("drop_climbable", ("chair", "cupboard", "floor")),
                  ("climb_up", ("chair", "cupboard", "floor")), ("pick_from", ("milk", "cupboard", "chair")),
                  ("climb_down", ("chair", "floor")), ("move_to", ("fridge", "floor")),
                  ("drop", ("milk", "fridge", "floor")), ("open", ("fridge", "floor")),
                  ("move_to_object", ("milk", "floor")), ("pick_up", ("milk", "floor")),
                  ("move_to", ("fridge", "floor")), ("place_inside", ("milk", "fridge", "floor")),
                  ("close", ("fridge", "floor"))]


def test_the_milk_set_down_by_the_fridge_keeps_clear_of_its_door_and_the_drive_back_names_it():
    from planners.door_sweep import swing_footprint
    from tamp.footprint import Footprint
    scene = load_scene("home", 4)
    goal = goal_from_key("home", "milk_in_fridge", initial_state(scene))
    plan = Plan(tuple(Step(a, args, 1.0) for a, args in SET_DOWN_FIRST), scene.domain, scene.name, goal.text)
    r = refine_plan(scene, plan, goal, seed=1, time_limit=240, cache=RefinementCache(), simplify=False)
    # seed 1 used to set the milk down at (0.97, 8.42), inside the leaf's swing, which opened through
    # it unchecked (issue 20): it is set down clear of the swing now
    steps = r.steps if isinstance(r, RefinedPlan) else r.partial
    milk, o = steps[8].after.poses["milk"], scene.catalogue["milk"]
    swing = swing_footprint(scene, "fridge", scene.poses["fridge"])
    assert not Footprint(milk.x, milk.y, o.size[0], o.size[1], milk.yaw).overlaps(swing)
    assert steps[9].after.joints[("fridge", "open")]
    if not isinstance(r, RefinedPlan):
        # the milk lies behind the open leaf: a drive back to the fridge is sealed off by its door,
        # and the search (which blocks that drive) plans around it
        assert r.blocked.doors == ("fridge",), r.reason
