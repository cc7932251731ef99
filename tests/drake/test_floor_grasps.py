"""Objects a stick pulls off furniture land on the floor, where the robot then grasps them.

The symbolic action (pull_with) puts the object on the floor; the refinement must move it
there geometrically too, or the pick that follows looks for it on the furniture (home/5's
apple, home/8's sponge: "IK found no grasp ... from level floor")."""

from __future__ import annotations

import pytest

pytest.importorskip("pydrake")

from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan, symbolic_states
from planners.validate import validate_plan
from tamp.footprint import Footprint
from tamp.plan import Step
from tamp.scenes import load_scene

from _plans import as_plan  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake

PULL_THEN_PICK = (
    ("move_to_object", ("stick", "floor")),
    ("pick_up", ("stick", "floor")),
    ("move_to", ("table_small", "floor")),
    ("pull_with", ("sponge", "table_small", "floor", "stick", "floor")),
    ("drop", ("stick", "table_small", "floor")),
    ("move_to_object", ("sponge", "floor")),
    ("pick_up", ("sponge", "floor")),
)


@pytest.fixture(scope="module")
def pulled():
    scene = load_scene("home", 8)   # the sponge lies on the small table, beyond the arm's reach
    plan = as_plan(scene, [Step(a, args, 1.0) for a, args in PULL_THEN_PICK])
    return scene, plan, refine_plan(scene, plan, None, seed=0, time_limit=90, simplify=False)


@pytest.mark.slow
def test_pulled_object_rests_on_the_floor_beyond_the_support(pulled):
    scene, plan, r = pulled
    assert isinstance(r, RefinedPlan), str(r)
    after_pull = r.steps[3].after
    p = after_pull.poses["sponge"]
    assert p.z == pytest.approx(0.0, abs=1e-9)
    t, o = scene.poses["table_small"], scene.catalogue["table_small"]
    table = Footprint(t.x, t.y, o.size[0], o.size[1], t.yaw)
    s = scene.catalogue["sponge"].size
    assert not table.overlaps(Footprint(p.x, p.y, s[0], s[1], p.yaw))
    # pulled towards the robot: it lands nearer the robot's base than it lay
    before, (bx, by) = scene.poses["sponge"], after_pull.base[:2]
    assert (p.x - bx) ** 2 + (p.y - by) ** 2 < (before.x - bx) ** 2 + (before.y - by) ** 2


@pytest.mark.slow
def test_pull_then_floor_pick_validates(pulled):
    scene, plan, r = pulled
    assert isinstance(r, RefinedPlan), str(r)
    assert r.final.grasp is not None and r.final.grasp.name == "sponge"
    rep = validate_plan(scene, r, None, symbolic_states(scene, plan)[1:])
    assert rep.ok, str(rep)
