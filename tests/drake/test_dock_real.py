"""A base that only the real geometry admits is docked into straight, checked on the real geometry.

home/3's cube_grey lies 0.55 m in from the small table's edge, by a leg: every base IK finds for it
puts the chassis within the planner's 2 cm inflation of the leg. The pick used to fail ("collides
as the robot drives there") in every context, and cubes_in_box ran out of time replanning."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan, symbolic_states
from planners.validate import validate_plan
from tamp.plan import Step
from tamp.scenes import load_scene

from _plans import as_plan  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake

PICK = (("move_to", ("table_small", "floor")), ("pick_from", ("cube_grey", "table_small", "floor")))


@pytest.mark.slow
def test_pick_by_the_table_leg_docks_on_the_real_geometry():
    scene = load_scene("home", 3)
    plan = as_plan(scene, [Step(a, args, 1.0) for a, args in PICK])
    r = refine_plan(scene, plan, None, seed=0, time_limit=90, simplify=False)
    assert isinstance(r, RefinedPlan), str(r)
    pick = r.steps[1]
    base_moves = [s for s in pick.segments if s.kind == "base"]
    assert base_moves and base_moves[-1].method == "straight"     # the last stretch in, straight
    assert pick.after.grasp is not None and pick.after.grasp.name == "cube_grey"
    report = validate_plan(scene, r, None, symbolic_states(scene, plan)[1:])
    assert report.ok, str(report)
