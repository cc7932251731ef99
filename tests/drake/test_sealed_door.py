"""A drive into the fridge's front that its open door seals off names the door (home/4)."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from planners.motion_plan import RefinementFailure
from planners.refine import RefinementCache, refine_plan
from tamp.plan import Plan, Step
from tamp.scenes import load_scene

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
    assert tuple(r.blocked) == ("no_path", "fridge", "sealed", "fridge"), r.reason
