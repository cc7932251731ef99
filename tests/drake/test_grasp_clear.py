"""A floor grasp that only a pushable thing blocks: the blocker is pushed aside first.

factory/2: the robot can grasp the stick (against the north wall) only from where the trolley
stands, and the trolley, too wide to hold, is pushed rather than carried. Drake finds no grasp as
the scene stands and one with the trolley gone; the symbolic side offers pick_up_cleared only
after push_aside has moved it, and the push plus the pick refine and validate on the real geometry.
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan
from tamp.actions import ActionModel
from tamp.actions.library import CLEARED
from tamp.footprint import Footprint
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def factory2():
    scene = load_scene("factory", 2)
    return scene, DrakeOracle(scene)


def test_the_stick_is_grasped_only_once_the_trolley_is_pushed_aside(factory2):
    scene, oracle = factory2
    state = initial_state(scene)
    model = ActionModel(state, oracle, lazy_geometry=True)
    facts = model.statics
    assert not facts.holds(("holdable", "trolley")) and facts.holds(("may_block", "trolley", "stick"))
    assert facts.holds(("g_grasp_clear", "stick", "floor", "trolley"))
    assert not facts.holds(("g_grasp_clear", "mop", "floor", "trolley"))    # grasped as the scene stands
    s = model.apply(state, model.find("move_to_object", ("stick", "floor")))
    cleared = model.find("pick_up_cleared", ("stick", "floor", "trolley"))
    assert cleared not in model.applicable(s.facts)                          # the trolley still stands there
    s = model.apply(state, model.find("move_to_object", ("trolley", "floor")))
    aside = model.find("push_aside", ("trolley", "stick", "floor"))
    assert aside in model.applicable(s.facts) and model.geo_ok(aside)
    s = model.apply(s, aside)
    assert s.holds(CLEARED, "trolley", "stick") and s.holds("on", "trolley", "floor")
    s = model.apply(s, model.find("move_to_object", ("stick", "floor")))
    assert cleared in model.applicable(s.facts) and model.geo_ok(cleared)


def test_the_trolley_pushed_aside_then_the_stick_picked_validates(factory2):
    scene, oracle = factory2
    steps = (Step("move_to_object", ("trolley", "floor"), 0.0),
             Step("push_aside", ("trolley", "stick", "floor"), 0.0),
             Step("move_to_object", ("stick", "floor"), 0.0),
             Step("pick_up_cleared", ("stick", "floor", "trolley"), 0.0))
    r = refine_plan(scene, Plan(steps, scene.domain, scene.name, ""), None, seed=0, time_limit=120, oracle=oracle,
                    simplify=False, validate=True)
    assert isinstance(r, RefinedPlan), str(r)
    cat, t0 = scene.catalogue, scene.poses["trolley"]
    t = r.steps[1].after.poses["trolley"]
    assert abs(t.x - t0.x) + abs(t.y - t0.y) > 0.5 and t.z == pytest.approx(0.0, abs=0.02)
    # the trolley no longer covers the base the stick is grasped from
    x, y, yaw = r.steps[3].segments[0].path.waypoints[0][:3]
    base = Footprint(float(x), float(y), 0.99, 0.67, float(yaw))
    assert not base.overlaps(Footprint(t.x, t.y, cat["trolley"].size[0], cat["trolley"].size[1], t.yaw))
    assert r.steps[3].after.grasp is not None and r.steps[3].after.grasp.name == "stick"
