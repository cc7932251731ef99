"""A ramp whose every spot against the upper level is taken: the blocker is moved aside first.

factory/2: each spot along the upper level's side facing the room collides with something standing
on the floor (the trolley, the gasoline, the red crate, the lift...); with the gasoline gone one is
free. The symbolic side offers the clearing step only for such a blocker, and the clearing plus the
ramp's place refine and validate on the real geometry.
"""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan
from tamp.actions import ActionModel
from tamp.actions.library import MOVED
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake

RAMP = ("ramp", "floor", "upper_floor")


@pytest.fixture(scope="module")
def factory2():
    scene = load_scene("factory", 2)
    return scene, DrakeOracle(scene)


def test_every_ramp_spot_is_taken_but_one_is_free_without_the_gasoline(factory2):
    scene, oracle = factory2
    state = initial_state(scene)
    model = ActionModel(state, oracle, lazy_geometry=True)
    facts = model.statics
    assert not facts.holds(("g_ramp", "ramp", "upper_floor"))
    assert facts.holds(("g_ramp_clear", "ramp", "upper_floor", "gasoline"))
    assert not facts.holds(("g_ramp_clear", "ramp", "upper_floor", "mop"))        # far from every spot
    plain = model.find("place_ramp", RAMP)
    assert not model.geo_ok(plain)
    # the gasoline moved aside, then the ramp placed at the spot it took
    s = model.apply(state, model.find("move_to_object", ("gasoline", "floor")))
    aside = model.find("move_aside", ("gasoline", "ramp", "floor", "upper_floor"))
    assert aside in model.applicable(s.facts) and model.geo_ok(aside)
    s = model.apply(s, aside)
    assert s.holds(MOVED, "gasoline") and s.holds("on", "gasoline", "floor")
    s = model.apply(s, model.find("move_to_object", ("ramp", "floor")))
    clear = model.find("place_ramp_clear", RAMP + ("gasoline",))
    assert clear in model.applicable(s.facts) and model.geo_ok(clear)
    # a thing whose absence frees no spot is never offered to move aside
    s = model.apply(state, model.find("move_to_object", ("mop", "floor")))
    assert not any(o.name == "move_aside" and model.geo_ok(o) for o in model.applicable(s.facts))


def test_the_gasoline_moved_aside_then_the_ramp_placed_and_driven_up_validates(factory2):
    scene, oracle = factory2
    steps = (Step("move_to_object", ("gasoline", "floor"), 0.0),
             Step("move_aside", ("gasoline", "ramp", "floor", "upper_floor"), 0.0),
             Step("move_to_object", ("ramp", "floor"), 0.0),
             Step("place_ramp_clear", RAMP + ("gasoline",), 0.0),
             Step("drive_up", RAMP, 0.0))
    r = refine_plan(scene, Plan(steps, scene.domain, scene.name, ""), None, seed=0, time_limit=120, oracle=oracle,
                    simplify=False, validate=True)
    assert isinstance(r, RefinedPlan), str(r)
    gas0, gas = scene.poses["gasoline"], r.steps[1].after.poses["gasoline"]
    assert abs(gas.x - gas0.x) + abs(gas.y - gas0.y) > 0.5 and gas.z == pytest.approx(0.0, abs=0.02)
    placed = r.steps[3].after.poses["ramp"]
    up = scene.poses["upper_floor"]
    edge = up.x - 0.5 * scene.catalogue["upper_floor"].size[0]
    assert placed.x + 0.5 * scene.catalogue["ramp"].size[0] == pytest.approx(edge - 0.07, abs=0.03)
    # where the gasoline stood: the ramp covers its old place along the side
    assert abs(placed.y - gas0.y) < 0.5 * scene.catalogue["ramp"].size[1]
    assert r.steps[4].after.level == "upper_floor"


def test_a_blocker_with_no_floor_room_off_the_ramps_spot_is_not_offered(factory2):
    # the trolley (1.1 x 0.9 m) frees the spot at y 8.25 once gone, but every floor spot around it
    # (tamp.ramps.aside_spots, where move_aside would set it down) covers that spot or its stand
    from tamp.geometry_oracle import MetricFactTable
    from tamp.actions.statics import StaticFacts
    scene, oracle = factory2
    state = initial_state(scene)
    for orc in (oracle, MetricFactTable(scene.catalogue)):
        facts = StaticFacts(state, orc)
        assert orc.can_set_ramp(facts.without(state, ["trolley"]), "ramp", "upper_floor")
        assert not facts.holds(("g_ramp_clear", "ramp", "upper_floor", "trolley"))
        assert facts.holds(("g_ramp_clear", "ramp", "upper_floor", "gasoline"))
