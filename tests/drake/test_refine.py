"""Motion refinement of symbolic plans (issue 5): OMPL motions against Drake, validated on real geometry."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("pydrake")

from planners.motion_plan import RefinedPlan, RefinementFailure
from planners.blocked import Blocked, Kind
from planners.refine import RefinementCache, family, refine_plan, symbolic_states
from planners.validate import validate_plan
from tamp.errors import TampError
from tamp.plan import Plan, Step
from tamp.scenes import load_scene

from _plans import bfs_plan  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def light_off():
    return bfs_plan("home", 1, "light_off", ["light_switch"])


def test_every_schema_has_a_family():
    from tamp.actions.library import BY_NAME
    fams = {family(n) for n in BY_NAME}
    assert {"move", "pick", "place", "press", "operate", "door", "level"} <= fams


def test_unknown_action_is_a_clear_error():
    scene = load_scene("home", 1)
    with pytest.raises(TampError, match="unknown action 'fly_to'"):
        symbolic_states(scene, Plan((Step("fly_to", ("fridge",), 1.0),)))


def test_inapplicable_step_is_a_clear_error():
    scene = load_scene("home", 1)
    with pytest.raises(TampError, match="not applicable"):
        symbolic_states(scene, Plan((Step("switch_off", ("light_switch", "floor"), 1.0),)))


@pytest.mark.slow
def test_home_light_off_refines_and_validates(light_off):
    scene, plan, goal = light_off
    r = refine_plan(scene, plan, goal, seed=0, time_limit=60)
    assert isinstance(r, RefinedPlan), str(r)
    assert [s.step for s in r.steps] == list(plan.steps)
    kinds = [seg.kind for seg in r.segments()]
    assert "base" in kinds and "approach" in kinds
    assert r.duration > 0 and all(seg.duration >= 0 for seg in r.segments())
    rep = validate_plan(scene, r, goal, symbolic_states(scene, plan)[1:])
    assert rep.ok, str(rep)
    back = RefinedPlan.from_json(json.dumps(r.to_dict()))
    assert back.duration == pytest.approx(r.duration, abs=1e-4)
    assert validate_plan(scene, back, goal).ok


@pytest.mark.slow
def test_same_seed_same_refined_plan(light_off):
    scene, plan, goal = light_off
    a = refine_plan(scene, plan, goal, seed=5, time_limit=60)
    b = refine_plan(scene, plan, goal, seed=5, time_limit=60)
    assert isinstance(a, RefinedPlan) and isinstance(b, RefinedPlan)
    da, db = a.to_dict(), b.to_dict()
    da.pop("stats"), db.pop("stats")
    assert da == db


@pytest.mark.slow
def test_cache_reuses_refined_steps(light_off):
    scene, plan, goal = light_off
    cache = RefinementCache()
    a = refine_plan(scene, plan, goal, seed=1, time_limit=60, cache=cache)
    hits = cache.hits
    b = refine_plan(scene, plan, goal, seed=1, time_limit=60, cache=cache)
    assert cache.hits == hits + len(plan.steps)
    assert a.to_dict()["steps"] == b.to_dict()["steps"]


@pytest.mark.slow
@pytest.mark.parametrize("domain,goal_name,objects", [
    ("home", "weight_on_paper", ["paper", "book"]),
    ("factory", "clean_water", ["water", "mop"]),
])
def test_refinement_validates_or_names_what_to_block(domain, goal_name, objects):
    scene, plan, goal = bfs_plan(domain, 1, goal_name, objects)
    r = refine_plan(scene, plan, goal, seed=0, time_limit=60)
    if isinstance(r, RefinedPlan):
        assert validate_plan(scene, r, goal, symbolic_states(scene, plan)[1:]).ok
    else:
        assert isinstance(r, RefinementFailure) and not r
        assert 0 <= r.step_index < len(plan.steps) and r.step == plan.steps[r.step_index]
        assert r.reason and isinstance(r.blocked, Blocked), str(r)
        assert len(r.partial) == r.step_index


def test_a_manipulation_ending_in_contact_fails_where_it_ends():
    """The validator checks the robot after every step on the real geometry with nothing ignored;
    the refiner checks the same at the end of a manipulation (so another base is tried there,
    not the whole plan refined, simplified and then rejected)."""
    import time

    from drake_scenes.reach import DrakeOracle
    from planners.refine import Refiner
    from planners.blocked import StepFailure
    from planners.refine.worlds import initial_geo

    scene = load_scene("home", 1)
    ref = Refiner(scene, DrakeOracle(scene, cache=False), 0, time.perf_counter() + 30.0, False, None)
    geo = initial_geo(scene)
    step = Step("pick_up", ("chair", "floor"), 2.0)
    ref.manip.clear_at_end(step, geo)          # the start pose touches nothing
    chair = geo.poses["chair"]
    inside = geo.with_q((chair.x, chair.y) + tuple(geo.q[2:]))
    with pytest.raises(StepFailure, match="touches something at the end") as e:
        ref.manip.clear_at_end(step, inside)
    assert e.value.blocked == Blocked(Kind.NO_RETREAT, obj="chair")
