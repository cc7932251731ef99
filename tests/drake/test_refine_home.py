"""Home goals that refine and validate end to end on scene 1 (the refiners' home fixes).

Each symbolic plan comes from the best-first search over the action model restricted to the
goal's objects (and the tools its plan needs), with the metric stand-in's facts (fast facts,
as `bench/plan_all.py --fast-facts`); the plan is then refined against Drake with OMPL and
validated independently on the real geometry at 1 cm.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.geo_state import GeoState
from planners.motion_plan import RefinedPlan
from planners.refine import Refiner, initial_geo, refine_plan, symbolic_states
from planners.refine.placing import drop_answers
from planners.refine.tip import ring_near_first
from planners.task_search import search
from planners.validate import validate_plan
from tamp.actions import ActionModel
from tamp.geometry_oracle import MetricFactTable
from tamp.goals import canonical_goals, ground_goal
from tamp.scenes import initial_state, load_scene
from tamp.state import Pose

pytestmark = pytest.mark.drake

# goal -> the objects the symbolic search may use on home scene 1 (and what the plan must use)
HOME_1 = {
    # (from the chair's top the milk is not set into the fridge: the robot stands on it now)
    "milk_in_fridge": (["milk", "fridge", "stool"], ["stool"]),
    "fruits_in_cupboard": (["apple", "orange", "banana", "cupboard", "table_small"], []),
    "cubes_in_box": (["box", "cube_red", "cube_green", "cube_grey", "cupboard"], []),
    "stick_paper": (["paper", "glue", "table_small", "wall_east"], ["glue"]),
}


def _plan(goal_name: str, objects: list[str]):
    scene = load_scene("home", 1)
    state = initial_state(scene)
    goal = ground_goal(canonical_goals("home")[goal_name], state)
    r = search(state, goal, model=ActionModel(state, MetricFactTable(scene.catalogue), objects=objects),
               time_budget=60)
    assert r.solved, f"no symbolic plan for home/1 {goal_name}: {r.stats.reason}"
    return scene, r.plan, goal


@pytest.mark.slow
@pytest.mark.parametrize("goal_name", sorted(HOME_1))
def test_home_goal_refines_and_validates_on_scene_1(goal_name):
    objects, tools = HOME_1[goal_name]
    scene, plan, goal = _plan(goal_name, objects)
    used = {a for s in plan.steps for a in s.args}
    assert set(tools) <= used, f"the plan does not use {tools}: {[str(s) for s in plan.steps]}"
    r = refine_plan(scene, plan, goal, seed=0, time_limit=120, oracle=DrakeOracle(scene), simplify=False,
                    validate=False)
    assert isinstance(r, RefinedPlan), str(r)
    rep = validate_plan(scene, r, goal, symbolic_states(scene, plan)[1:])
    assert rep.ok, str(rep)
    assert not goal.unsatisfied(symbolic_states(scene, plan)[-1])
    assert r.duration > 0


# ---------------------------------------------------------------------- the pieces, on scene 1


def _refiner(scene):
    import time
    return Refiner(scene, DrakeOracle(scene), 0, time.perf_counter() + 60.0, False, None)


def test_drop_spots_keep_the_object_inside_the_room_and_off_the_furniture():
    from tamp.footprint import Footprint
    scene = load_scene("home", 1)
    ref = _refiner(scene)
    st = initial_state(scene)
    chair = scene.catalogue["chair"]
    spots = [a.place_pose for _, a in zip(range(4), drop_answers(ref.cx, st, "chair", "fridge", "floor"))]
    assert spots, "no floor spot by the fridge for the chair"
    fridge = st.footprint("fridge")
    for p in spots:
        fp = Footprint(p.x, p.y, chair.size[0], chair.size[1], p.yaw)
        assert not fp.overlaps(fridge)
        for x, y in fp.corners():   # the room is 7 x 12.5 with its walls on the border
            assert 0.05 < x < 6.95 and 0.05 < y < 12.45


def test_a_taken_spot_is_detected_and_free_spots_avoid_what_rests_there():
    scene = load_scene("home", 1)
    ref = _refiner(scene)
    st = initial_state(scene)
    geo = initial_geo(scene)
    spot = geo.poses["apple"]            # on the small table
    assert ref.placing.spot_taken(st, geo, "orange", spot, "table_small")
    free = ref.placing.free_place_spots(st, geo, "orange", "on", "table_small", spot)
    assert free
    assert not any(ref.placing.spot_taken(st, geo, "orange", p, "table_small") for p in free)


def test_wall_normal_points_into_the_room():
    scene = load_scene("home", 1)
    ref = _refiner(scene)
    for wall in ("wall_east", "wall_west", "wall_north", "wall_south"):
        n = ref.placing.wall_normal(wall)
        p = scene.poses[wall]
        assert math.isclose(float(np.linalg.norm(n)), 1.0) and n[2] == 0.0
        assert n[0] * (3.5 - p.x) + n[1] * (5.0 - p.y) > 0.0


def test_bin_release_is_above_the_rim():
    scene = load_scene("home", 1)
    ref = _refiner(scene)
    rim = scene.poses["dumpster"].z + scene.catalogue["dumpster"].size[2]
    drop = ref.placing.bin_drop("bottle_red", "dumpster", Pose(6.0, 11.5, 0.03, 0.0))
    assert drop == pytest.approx(rim + 0.05 - 0.03)


def test_candidate_bases_come_ring_by_ring_nearest_the_robot_first():
    geo = GeoState((0.0, 0.0, 0.0, 0, 0, 0, 0, 0, 0), "floor", 0.0, None, {}, {})
    centre = (5.0, 0.0)
    bases = [(5.0 + 0.8, 0.0, 0.0), (5.0 - 0.5, 0.0, 0.0), (5.0 + 0.5, 0.0, 0.0), (5.0 - 0.8, 0.0, 0.0)]
    out = ring_near_first(geo, bases, centre)
    assert out == [(4.5, 0.0, 0.0), (5.5, 0.0, 0.0), (4.2, 0.0, 0.0), (5.8, 0.0, 0.0)]
